#include "grid_search.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <sstream>
#ifdef __SSE2__
#include <emmintrin.h>
#endif
#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define QP_PACK_AVX2 1
#endif

#include "quadplan/frontend/jps.h"
#include "quadplan/map/path_utils.h"

namespace quadplan {

std::string GridSearchParams::validate() const {
  if (heuristic != "euclidean" && heuristic != "octile")
    return "heuristic must be 'euclidean' or 'octile' (got '" + heuristic + "')";
  return checkRanges(*this);
}

namespace detail {

namespace {
// The stop condition reads the clock; checking it every expansion would cost more than a JPS
// expansion in open space.
constexpr int64_t kStopCheckInterval = 256;
constexpr double kSqrt2 = 1.4142135623730951;
constexpr double kSqrt3 = 1.7320508075688772;
// Collinearity tolerance of the post-processing [m] (pure floating-point noise level).
constexpr double kCollinearTol = 1e-9;

bool heapWorse(const std::pair<double, double>& a, const std::pair<double, double>& b) {
  return a.first > b.first || (a.first == b.first && a.second < b.second);
}
}  // namespace

namespace {
// The pipeline makes a new front-end per episode; a fresh 2.5 MB of JPS bit rows per instance
// costs more in page faults than filling them. Destroyed instances leave their bit rows to the
// next one on the same thread (at most two instances' worth kept).
constexpr size_t kMaxPooledRows = 6;
std::vector<std::vector<uint64_t>>& bitRowPool() {
  thread_local std::vector<std::vector<uint64_t>> pool;
  return pool;
}
std::vector<std::vector<uint64_t>>& knownRowPool() {
  thread_local std::vector<std::vector<uint64_t>> pool;
  return pool;
}
}  // namespace

std::vector<GridSearch::NodeTable>& GridSearch::tablePool() {
  thread_local std::vector<NodeTable> pool;
  return pool;
}

GridSearch::~GridSearch() {
  if (use_jps_ && tablePool().size() < 2) tablePool().push_back(std::move(table_));
  for (auto* rows : {bits_, known_}) {
    auto& pool = rows == bits_ ? bitRowPool() : knownRowPool();
    for (int a = 0; a < 3; ++a)
      if (rows[a].capacity() > 0 && pool.size() < kMaxPooledRows)
        pool.push_back(std::move(rows[a]));
  }
}

GridSearch::GridSearch(bool use_jps) : use_jps_(use_jps), tables_(jpsTables()) {
  if (use_jps_ && !tablePool().empty()) {
    table_ = std::move(tablePool().back());
    tablePool().pop_back();
  }
  for (auto* rows : {bits_, known_}) {
    auto& pool = rows == bits_ ? bitRowPool() : knownRowPool();
    for (int a = 0; a < 3 && use_jps_ && !pool.empty(); ++a) {
      rows[a] = std::move(pool.back());
      pool.pop_back();
    }
  }
  for (int b = 0; b < kNumBlockBits; ++b) {
    const Vec3i e = jps::bitOffset(b);
    offset_[b] = e;
    // Exact constants (not sqrt of the offset) keep A* and JPS sums bit-comparable.
    const int r2 = e.squaredNorm();
    step_len_[b] = r2 == 1 ? 1.0 : r2 == 2 ? kSqrt2 : r2 == 3 ? kSqrt3 : 0.0;
    if (r2 >= 2) {
      const JpsDirTable& t = tables_.dir[b];
      DiagMove& dm = diag_move_[b];
      dm.req = tables_.move_req[b];
      dm.has_rules = !t.rules.empty();
      dm.layer_lo = t.layer_lo;
      dm.layer_hi = t.layer_hi;
      dm.n_sub = static_cast<int>(t.sub_dirs.size());
      for (int i = 0; i < dm.n_sub && i < 6; ++i) {
        dm.sub[i] = t.sub_dirs[i];
        dm.sub_req[i] = tables_.move_req[t.sub_dirs[i]];
        dm.sub_rank[i] = tables_.dir[t.sub_dirs[i]].rank;
      }
      if (r2 == 2) {
        static const std::array<PlanarFn, 36> table =
            planarTable(std::make_index_sequence<36>());
        auto axisSign = [](int bit, int* a, int* sign_pos) {
          const Vec3i e = jps::bitOffset(bit);
          *a = e.x() != 0 ? 0 : e.y() != 0 ? 1 : 2;
          *sign_pos = e(*a) > 0 ? 1 : 0;
        };
        int a0, p0, a1, p1;
        axisSign(dm.sub[0], &a0, &p0);
        axisSign(dm.sub[1], &a1, &p1);
        planar_fn_[b] = table[a0 * 12 + p0 * 6 + a1 * 2 + p1];
      }
    }
    if (r2 == 1) {
      AxisMove& am = axis_move_[b];
      am.axis = e.x() != 0 ? 0 : e.y() != 0 ? 1 : 2;
      am.sign = e(am.axis);
      am.p1 = am.axis == 0 ? 1 : 0;
      am.p2 = am.axis == 2 ? 1 : 2;
    }
  }
}

int64_t GridSearch::padIndex(const Vec3i& ijk) const {
  return (static_cast<int64_t>(ijk.z()) + 1) * stride_z_ +
         (static_cast<int64_t>(ijk.y()) + 1) * stride_y_ + (ijk.x() + 1);
}

Vec3i GridSearch::padCoords(int64_t idx) const {
  return Vec3i(static_cast<int>(idx % stride_y_), static_cast<int>((idx / stride_y_) % pdims_.y()),
               static_cast<int>(idx / stride_z_));
}

namespace {
constexpr uint64_t kFnvPrime = 1099511628211ull;
// FNV-1a style over the geometry.
uint64_t geometryHash(const VoxelGrid& map) {
  uint64_t h = 1469598103934665603ull;
  auto mix = [&h](uint64_t w) { h = (h ^ w) * kFnvPrime; };
  const Vec3i& d = map.dims();
  mix(static_cast<uint64_t>(d.x()) | static_cast<uint64_t>(d.y()) << 21 |
      static_cast<uint64_t>(d.z()) << 42);
  for (double v : {map.origin().x(), map.origin().y(), map.origin().z(), map.resolution()}) {
    uint64_t w;
    std::memcpy(&w, &v, sizeof w);
    mix(w);
  }
  return h;
}
// The occupancy hashed row by row (x-rows of the map, in memory order) in four independent
// lanes (a single multiply chain is latency-bound): the JPS grid build hashes each row while
// it packs it, so a fresh instance reads the occupancy once.
struct RowHash {
  uint64_t lane[4];
  explicit RowHash(uint64_t h) : lane{h, h ^ 1, h ^ 2, h ^ 3} {}
  void row(const uint8_t* src, int n) {
    int i = 0;
    for (; i + 32 <= n; i += 32)
      for (int l = 0; l < 4; ++l) {
        uint64_t w;
        std::memcpy(&w, src + i + 8 * l, sizeof w);
        lane[l] = (lane[l] ^ w) * kFnvPrime;
      }
    for (; i + 8 <= n; i += 8) {
      uint64_t w;
      std::memcpy(&w, src + i, sizeof w);
      lane[1] = (lane[1] ^ w) * kFnvPrime;
    }
    for (; i < n; ++i) lane[2] = (lane[2] ^ src[i]) * kFnvPrime;
  }
  uint64_t finish(uint64_t h) const {
    for (uint64_t l : lane) h = (h ^ l) * kFnvPrime;
    return h;
  }
};
}  // namespace

uint64_t GridSearch::fingerprint(const VoxelGrid& map) {
  const uint64_t h = geometryHash(map);
  RowHash rh(h);
  const std::vector<uint8_t>& occ = map.data();
  const int nx = map.dims().x();
  const int64_t rows = static_cast<int64_t>(map.dims().y()) * map.dims().z();
  for (int64_t r = 0; r < rows; ++r) rh.row(&occ[r * nx], nx);
  return rh.finish(h);
}

void GridSearch::buildGrid(const VoxelGrid& map) {
  // Same shape: rebuild only if the content changed. Otherwise the build computes the
  // fingerprint in passing (JPS).
  if (built_ && dims_ == map.dims() && fingerprint(map) == map_fingerprint_) return;
  built_ = true;
  dims_ = map.dims();
  pdims_ = dims_ + Vec3i::Constant(2);
  stride_y_ = pdims_.x();
  stride_z_ = static_cast<int64_t>(pdims_.x()) * pdims_.y();
  for (int b = 0; b < kNumBlockBits; ++b)
    off_[b] = offset_[b].x() + offset_[b].y() * stride_y_ + offset_[b].z() * stride_z_;
  const size_t n = static_cast<size_t>(stride_z_ * pdims_.z());
  if (!use_jps_ && nodes_.size() != n) {
    nodes_.assign(n, Node{0.0, 0, 0});
    run_ = 0;
  }
  if (use_jps_) {
    map_fingerprint_ = buildBits(map);
  } else {
    buildBytes(map);
    map_fingerprint_ = fingerprint(map);
  }
}

void GridSearch::buildBytes(const VoxelGrid& map) {
  blocked_.assign(static_cast<size_t>(stride_z_ * pdims_.z()), 1);
  const std::vector<uint8_t>& occ = map.data();
  for (int k = 0; k < dims_.z(); ++k)
    for (int j = 0; j < dims_.y(); ++j) {
      const uint8_t* src = &occ[(static_cast<int64_t>(k) * dims_.y() + j) * dims_.x()];
      uint8_t* dst = &blocked_[padIndex(Vec3i(0, j, k))];
      for (int i = 0; i < dims_.x(); ++i) dst[i] = src[i] ? 1 : 0;
    }
}

namespace {
// Packs 8 bytes holding 0 or 1 into 8 bits (byte k -> bit k). The products' partial terms
// land on distinct bit positions, so no carry reaches the top byte.
inline uint64_t pack8(uint64_t w) {
  return ((w & 0x0101010101010101ull) * 0x0102040810204080ull) >> 56;
}

// In-place 64x64 bit-matrix transpose (bit c of a[r] <-> bit r of a[c]) by recursive block
// swaps (Hacker's Delight, 7-3, least-significant-bit-first convention). Each round is written
// as contiguous runs of j words so that the wide rounds vectorise (AVX2 clone: 4 words per
// operation); the map's y and z rows are built with ~800 of these per episode.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("avx2", "default")))
#endif
void transpose64(uint64_t a[64]) {
  uint64_t m = 0x00000000FFFFFFFFull;
  for (int j = 32; j != 0; j >>= 1, m ^= m << j) {
    for (int base = 0; base < 64; base += 2 * j) {
      uint64_t* lo = a + base;
      uint64_t* hi = a + base + j;
      for (int k = 0; k < j; ++k) {
        const uint64_t t = ((lo[k] >> j) ^ hi[k]) & m;
        hi[k] ^= t;
        lo[k] ^= t << j;
      }
    }
  }
}
}  // namespace

#ifdef QP_PACK_AVX2
namespace {
// 32 voxels per compare + movemask where the CPU has AVX2 (the baseline build is x86-64 v1);
// returns how many bytes it packed (a multiple of 32).
__attribute__((target("avx2"))) int packAvx2(const uint8_t* src, int n, uint64_t* tmp) {
  int i = 0;
  for (; i + 32 <= n; i += 32) {
    const __m256i v = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(src + i));
    const uint32_t free32 = static_cast<uint32_t>(
        _mm256_movemask_epi8(_mm256_cmpeq_epi8(v, _mm256_setzero_si256())));
    tmp[i >> 6] |= static_cast<uint64_t>(~free32) << (i & 63);
  }
  return i;
}
bool hasAvx2() {
  static const bool has = (__builtin_cpu_init(), __builtin_cpu_supports("avx2"));
  return has;
}
}  // namespace
#endif

namespace {
#ifndef QP_PACK_AVX2
bool hasAvx2() { return false; }
#endif
// Ors the bits of n occupancy bytes (0 / 1) into out (zeroed by the caller): 32 bytes per
// AVX2 compare if use_avx2, then 16 per SSE2 compare if use_sse2 (baseline on x86-64), then 8
// per multiply, then one by one. jps::packOccupancyRow() lets the tests force each path.
inline void packRow(const uint8_t* src, int n, uint64_t* out, bool use_avx2, bool use_sse2) {
  int i = 0;
#ifdef QP_PACK_AVX2
  if (use_avx2) i = packAvx2(src, n, out);
#else
  (void)use_avx2;
#endif
#ifdef __SSE2__
  if (use_sse2)
    for (; i + 16 <= n; i += 16) {
      const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(src + i));
      const uint32_t free16 =
          static_cast<uint32_t>(_mm_movemask_epi8(_mm_cmpeq_epi8(v, _mm_setzero_si128())));
      out[i >> 6] |= static_cast<uint64_t>(~free16 & 0xFFFFu) << (i & 63);
    }
#else
  (void)use_sse2;
#endif
  for (; i + 8 <= n; i += 8) {
    uint64_t w;
    std::memcpy(&w, src + i, sizeof w);
    out[i >> 6] |= pack8(w) << (i & 63);
  }
  for (; i < n; ++i) out[i >> 6] |= static_cast<uint64_t>(src[i] != 0) << (i & 63);
}
}  // namespace

uint64_t GridSearch::buildBits(const VoxelGrid& map) {
  const int px = pdims_.x(), py = pdims_.y(), pz = pdims_.z();
  for (int a = 0; a < 3; ++a) {
    words_[a] = (pdims_(a) + 63) / 64;
    row_stride_[a] = 3 * words_[a];
    const int64_t rows = static_cast<int64_t>(px) * py * pz / pdims_(a);
    // No fill: every blocked word is written below, candidate words when first computed
    // (a 2.5 MB memset per episode otherwise).
    bits_[a].resize(static_cast<size_t>(rows * row_stride_[a]));
    known_[a].resize(static_cast<size_t>(rows * 2 * words_[a]));
    cand_ready_[a].assign(static_cast<size_t>((rows * 2 * words_[a] + 63) / 64), 0ull);
  }
  const int wx = words_[0], sx = row_stride_[0];
  row_bytes_x_ = static_cast<int64_t>(sx) * 8;
  plane_bytes_x_ = row_bytes_x_ * py;
  uint64_t* bx = bits_[0].data();
  // x-rows: pack the occupancy bytes (0/1 by VoxelGrid's invariant) 8 at a time, shifted by
  // one voxel for the padding; border rows and the two end voxels blocked.
  const std::vector<uint8_t>& occ = map.data();
  const int nx = dims_.x();
  const uint64_t geometry = geometryHash(map);
  RowHash rh(geometry);
  const bool has_avx2 = hasAvx2();
  std::vector<uint64_t> tmp(static_cast<size_t>(wx), 0ull);
  for (int k = 0; k < pz; ++k)
    for (int j = 0; j < py; ++j) {
      uint64_t* row = bx + (static_cast<int64_t>(k) * py + j) * sx;
      if (k == 0 || j == 0 || k == pz - 1 || j == py - 1) {
        for (int w = 0; w < wx; ++w) row[w] = 0;
        for (int i = 0; i < px; ++i) row[i >> 6] |= 1ull << (i & 63);
        continue;
      }
      const uint8_t* src = &occ[(static_cast<int64_t>(k - 1) * dims_.y() + (j - 1)) * nx];
      std::fill(tmp.begin(), tmp.end(), 0ull);
      packRow(src, nx, tmp.data(), has_avx2, true);
      rh.row(src, nx);  // in L1 now
      for (int w = 0; w < wx; ++w) row[w] = (tmp[w] << 1) | (w > 0 ? tmp[w - 1] >> 63 : 0ull);
      row[0] |= 1ull;
      row[(px - 1) >> 6] |= 1ull << ((px - 1) & 63);
    }
  // y- and z-rows: built lazily per 64-voxel block (fillBlock): a search reads a fraction
  // of them, and the transposes were a third of the per-map set-up.
  for (int a = 1; a < 3; ++a) block_ready_[a].assign(static_cast<size_t>(pdims_(3 - a) * wx), 0);
  return rh.finish(geometry);
}

// The rows along axis a (1: y, 2: z) at p2 = c(z) (a = 1) or c(y) (a = 2) and x in
// [64 ib, 64 ib + 63]: 64 x 64 transposes of the x-row words.
void GridSearch::fillBlock(int a, int p2, int ib) {
  block_ready_[a][static_cast<size_t>(p2) * words_[0] + ib] = 1;
  const int px = pdims_.x(), py = pdims_.y();
  const int sx = row_stride_[0], sa = row_stride_[a];
  const uint64_t* bx = bits_[0].data();
  uint64_t* out = bits_[a].data();
  const int n = pdims_(a);
  uint64_t blk[64];
  for (int tb = 0; tb < words_[a]; ++tb) {
    for (int r = 0; r < 64; ++r) {
      const int t = 64 * tb + r;  // coordinate along a
      if (t >= n) {
        blk[r] = 0ull;
        continue;
      }
      const int64_t xrow = a == 1 ? static_cast<int64_t>(p2) * py + t
                                  : static_cast<int64_t>(t) * py + p2;
      blk[r] = bx[xrow * sx + ib];
    }
    transpose64(blk);
    for (int c = 0; c < 64 && 64 * ib + c < px; ++c)
      out[(static_cast<int64_t>(p2) * px + 64 * ib + c) * sa + tb] = blk[c];
  }
}

void GridSearch::computeCandWord(int a, int sgn, int64_t row, int w, int64_t ready_index) {
  const int W = words_[a], S = row_stride_[a];
  cand_ready_[a][ready_index >> 6] |= 1ull << (ready_index & 63);
  const int p1 = a == 0 ? 1 : 0;
  const int64_t n1 = pdims_(p1);
  if (a != 0) {  // the 8 neighbour rows (rows through free voxels: never a border)
    const int u = static_cast<int>(row % n1), v = static_cast<int>(row / n1);
    for (int dv = -1; dv <= 1; ++dv)
      for (int ib = (u - 1) >> 6; ib <= (u + 1) >> 6; ++ib) ensureBlock(a, v + dv, ib);
  }
  const uint64_t* base = bits_[a].data();
  uint64_t out = 0;
  for (int dv = -1; dv <= 1; ++dv)
    for (int du = -1; du <= 1; ++du) {
      if (du == 0 && dv == 0) continue;
      const uint64_t* r = base + (row + dv * n1 + du) * S;
      const uint64_t back = sgn == 0 ? (r[w] << 1) | (w > 0 ? r[w - 1] >> 63 : 0)
                                     : (r[w] >> 1) | (w + 1 < W ? r[w + 1] << 63 : 0);
      out |= back & ~r[w];
    }
  candRow(a, sgn, row)[w] = out;
  knownRow(a, sgn, row)[w] = 0;
}

double GridSearch::heuristic(const Vec3i& c) const {
  const Vec3 d = c.cast<double>() - target_;
  switch (heuristic_) {
    case HeuristicKind::kEuclidean:
      return d.norm();
    case HeuristicKind::kOctile: {
      const double x = std::abs(d.x()), y = std::abs(d.y()), z = std::abs(d.z());
      // Sorted without a branch per comparison: lo <= mid <= hi.
      const double lo = std::min(std::min(x, y), z), hi = std::max(std::max(x, y), z);
      const double mid = std::max(std::min(x, y), std::min(std::max(x, y), z));
      return kSqrt3 * lo + kSqrt2 * (mid - lo) + (hi - mid);
    }
    case HeuristicKind::kBall:
      return std::max(0.0, d.norm() - tol_vox_);
  }
  return 0.0;
}

void GridSearch::relax(int64_t from, int64_t to, double g, int dir_bit, const Vec3i& to_coords) {
  Node& n = node(to);
  const uint32_t st = n.tag >> 8;
  if (st == run_ + 1) return;  // closed: final under a consistent heuristic
  if (st == run_ && g >= n.g) return;
  n.g = g;
  n.parent = static_cast<uint32_t>(from);
  n.tag = (run_ << 8) | static_cast<uint32_t>(dir_bit);
  heap_.push_back({g + heuristic(to_coords), g, static_cast<uint32_t>(to), to_coords.x(),
                   to_coords.y(), to_coords.z()});
  std::push_heap(heap_.begin(), heap_.end(), [](const HeapEntry& a, const HeapEntry& b) {
    return heapWorse({a.f, a.g}, {b.f, b.g});
  });
  ++pushes_;
}

void GridSearch::expandAStar(int64_t v, const Vec3i& c) {
  const uint32_t m = gatherMaskBytes(v);
  const double g = node(v).g;
  for (int b = 0; b < kNumBlockBits; ++b) {
    if (b == kCentreBit || (m & tables_.move_req[b])) continue;
    relax(v, v + off_[b], g + step_len_[b], b, c + offset_[b]);
  }
}

int GridSearch::jump(int64_t x, const Vec3i& c, int d_bit, uint32_t m) {
  const int rank = tables_.dir[d_bit].rank;
  return rank == 1 ? jumpStraight(c, d_bit)
                   : rank == 2 ? (this->*planar_fn_[d_bit])(x, c, d_bit, m)
                               : jumpDiagonal(x, c, d_bit, m);
}

// Axis jump, 64 voxels per word. Along the row, the stop candidates are the first blocked
// voxel, goal voxels, and every position where the ring filter fails (precomputed in cand_);
// candidates get the exact forced-neighbour test.
template <int A, int S>
int GridSearch::jumpStraightT(const Vec3i& c) {
  constexpr int a = A, p1 = A == 0 ? 1 : 0, p2 = A == 2 ? 1 : 2, s = S;
  constexpr int d_bit = jps::cellBit(A == 0 ? S : 0, A == 1 ? S : 0, A == 2 ? S : 0);
  // Goal positions on this row: [goal_lo, goal_hi] (empty if goal_lo > goal_hi).
  int goal_lo = 1, goal_hi = 0;
  if (heuristic_ == HeuristicKind::kBall) {
    const double du = c(p1) - target_(p1), dv = c(p2) - target_(p2);
    const double h2 = tol_vox_ * tol_vox_ - du * du - dv * dv;
    if (h2 >= 0.0) {
      const double h = std::sqrt(h2);
      goal_lo = static_cast<int>(std::ceil(target_(a) - h));
      goal_hi = static_cast<int>(std::floor(target_(a) + h));
      // Agree exactly with inBall() (used by A*) at the rounded ends.
      Vec3i ct = c;
      auto in = [&](int t) {
        ct(a) = t;
        return inBall(ct);
      };
      while (in(goal_lo - 1)) --goal_lo;
      while (goal_lo <= goal_hi && !in(goal_lo)) ++goal_lo;
      while (in(goal_hi + 1)) ++goal_hi;
      while (goal_hi >= goal_lo && !in(goal_hi)) --goal_hi;
    }
  } else if (goal_pad_(p1) == c(p1) && goal_pad_(p2) == c(p2)) {
    goal_lo = goal_hi = goal_pad_(a);
  }
  const int64_t row = static_cast<int64_t>(c(p2)) * pdims_(p1) + c(p1);
  // Rows along y and z exist once ensureCand() ran for the row (it fills their blocks).
  const uint64_t* axis = &bits_[a][row * row_stride_[a]];
  constexpr int sgn = s > 0 ? 0 : 1;
  uint64_t* cand = candRow(a, sgn, row);
  const int start = c(a);
  const int first = start + s;
  for (int w = first >> 6;; w += s) {
    ensureCand(a, sgn, row, w);
    const uint64_t blocked = axis[w];
    uint64_t goal_bits = 0;
    const int lo = std::max(goal_lo, w << 6), hi = std::min(goal_hi, (w << 6) + 63);
    if (lo <= hi) {
      const int n = hi - lo + 1;
      goal_bits = (n == 64 ? ~0ull : ((1ull << n) - 1)) << (lo - (w << 6));
    }
    uint64_t bits = blocked | cand[w] | goal_bits;
    if (w == (first >> 6)) {
      const int o = first & 63;
      bits &= s > 0 ? (~0ull << o) : (o == 63 ? ~0ull : ((1ull << (o + 1)) - 1));
    }
    while (bits) {
      const int o = s > 0 ? __builtin_ctzll(bits) : 63 - __builtin_clzll(bits);
      const uint64_t bit = 1ull << o;
      bits &= ~bit;
      const int steps = ((w << 6) + o - start) * s;
      if (blocked & bit) {
        jump_steps_ += steps;
        return 0;
      }
      Vec3i ct = c;
      ct(a) += steps * s;
      uint64_t& known = knownRow(a, s > 0 ? 0 : 1, row)[w];
      if ((goal_bits & bit) || (known & bit)) {
        jump_steps_ += steps;
        return steps;
      }
      if (tables_.forced(d_bit, gatherMaskBits(ct))) {
        known |= bit;
        jump_steps_ += steps;
        return steps;
      }
      cand[w] &= ~bit;  // not forced
    }
  }
}

int GridSearch::jumpStraight(const Vec3i& c, int d_bit) {
  const AxisMove& am = axis_move_[d_bit];
  switch (am.axis * 2 + (am.sign > 0)) {
    case 0: return jumpStraightT<0, -1>(c);
    case 1: return jumpStraightT<0, 1>(c);
    case 2: return jumpStraightT<1, -1>(c);
    case 3: return jumpStraightT<1, 1>(c);
    case 4: return jumpStraightT<2, -1>(c);
    default: return jumpStraightT<2, 1>(c);
  }
}

template <int A, int S>
inline int GridSearch::straightQuickT(const Vec3i& c) {
  constexpr int P1 = A == 0 ? 1 : 0, P2 = A == 2 ? 1 : 2;
  const int64_t row = static_cast<int64_t>(c(P2)) * pdims_(P1) + c(P1);
  return straightQuickRowT<A, S>(c, &bits_[A][row * row_stride_[A]],
                                 (2 * row + (S > 0 ? 0 : 1)) * words_[A]);
}

template <int A, int S>
inline int GridSearch::straightQuickRowT(const Vec3i& c, const uint64_t* axis, int64_t ready) {
  constexpr int P1 = A == 0 ? 1 : 0, P2 = A == 2 ? 1 : 2;
  if (heuristic_ == HeuristicKind::kBall) {
    const double du = c(P1) - target_(P1), dv = c(P2) - target_(P2);
    if (du * du + dv * dv <= tol_vox_ * tol_vox_ + 1e-9) return -1;  // row may cross the ball
  } else if (goal_pad_(P1) == c(P1) && goal_pad_(P2) == c(P2)) {
    return -1;
  }
  const int first = c(A) + S, w = first >> 6, o = first & 63;
  const int64_t i = ready + w;  // this word's index among the row's (direction's) words
  if (!((cand_ready_[A][i >> 6] >> (i & 63)) & 1u)) {
    const int64_t row = static_cast<int64_t>(c(P2)) * pdims_(P1) + c(P1);
    computeCandWord(A, S > 0 ? 0 : 1, row, w, i);
  }
  const uint64_t blocked = axis[w];
  uint64_t bits = blocked | axis[words_[A] * (S > 0 ? 1 : 2) + w];
  if constexpr (S > 0)
    bits &= ~0ull << o;
  else
    bits &= o == 63 ? ~0ull : ((1ull << (o + 1)) - 1);
  if (!bits) return quickRestT<A, S>(c, axis, ready, w + S);
  const int t = S > 0 ? __builtin_ctzll(bits) : 63 - __builtin_clzll(bits);
  if ((blocked >> t) & 1u) return 0;
  return (known_[A][i] >> t) & 1u ? 1 : -1;  // verified forced: succeeds
}

// The quick test past its first word, word by word to the row's first stop (the row's border
// voxel is blocked, so there is one): only an unverified candidate needs the full jump.
template <int A, int S>
int GridSearch::quickRestT(const Vec3i& c, const uint64_t* axis, int64_t ready, int w) {
  constexpr int P1 = A == 0 ? 1 : 0, P2 = A == 2 ? 1 : 2;
  const uint64_t* cand = axis + words_[A] * (S > 0 ? 1 : 2);
  for (;; w += S) {
    const int64_t i = ready + w;
    if (!((cand_ready_[A][i >> 6] >> (i & 63)) & 1u)) {
      const int64_t row = static_cast<int64_t>(c(P2)) * pdims_(P1) + c(P1);
      computeCandWord(A, S > 0 ? 0 : 1, row, w, i);
    }
    const uint64_t blocked = axis[w], bits = blocked | cand[w];
    if (!bits) continue;
    const int t = S > 0 ? __builtin_ctzll(bits) : 63 - __builtin_clzll(bits);
    if ((blocked >> t) & 1u) return 0;
    return (known_[A][i] >> t) & 1u ? 1 : -1;
  }
}

inline int GridSearch::straightQuick(const Vec3i& c, int d_bit) {
  const AxisMove& am = axis_move_[d_bit];
  switch (am.axis * 2 + (am.sign > 0)) {
    case 0: return straightQuickT<0, -1>(c);
    case 1: return straightQuickT<0, 1>(c);
    case 2: return straightQuickT<1, -1>(c);
    case 3: return straightQuickT<1, 1>(c);
    case 4: return straightQuickT<2, -1>(c);
    default: return straightQuickT<2, 1>(c);
  }
}

// Planar diagonal: forced neighbours only off-plane (the layer filter of jps.h), then the two
// axis sub-jumps, decided from the current word where possible (straightQuick).
template <int A0, int S0, int A1, int S1>
int GridSearch::jumpPlanar(int64_t x, Vec3i c, int d_bit, uint32_t m) {
  // The per-step constants and the step counter in locals: the out-of-line candidate
  // computations would otherwise force a reload of the members after every sub-jump test.
  const DiagMove& dm = diag_move_[d_bit];
  const uint32_t req = dm.req, sub0 = dm.sub_req[0], sub1 = dm.sub_req[1];
  const uint32_t layer_lo = dm.layer_lo, layer_hi = dm.layer_hi;
  const bool has_rules = dm.has_rules;
  const int64_t step = off_[d_bit];
  const Vec3i d = offset_[d_bit];
  // The x-row through c, and the rows of the two sub-jumps (their words and the index of
  // their candidate / readiness words), advance by a constant per step.
  const unsigned char* xrow = xRowBytes(c);
  const int64_t xrow_step = (d.z() * static_cast<int64_t>(pdims_.y()) + d.y()) * row_bytes_x_;
  constexpr int Q0 = A0 == 0 ? 1 : 0, R0 = A0 == 2 ? 1 : 2;  // the other axes of A0's rows
  constexpr int Q1 = A1 == 0 ? 1 : 0, R1 = A1 == 2 ? 1 : 2;
  const int64_t row0 = static_cast<int64_t>(c(R0)) * pdims_(Q0) + c(Q0);
  const int64_t row1 = static_cast<int64_t>(c(R1)) * pdims_(Q1) + c(Q1);
  const int64_t drow0 = static_cast<int64_t>(d(R0)) * pdims_(Q0) + d(Q0);
  const int64_t drow1 = static_cast<int64_t>(d(R1)) * pdims_(Q1) + d(Q1);
  const uint64_t* axis0 = bits_[A0].data() + row0 * row_stride_[A0];
  const uint64_t* axis1 = bits_[A1].data() + row1 * row_stride_[A1];
  const int64_t daxis0 = drow0 * row_stride_[A0], daxis1 = drow1 * row_stride_[A1];
  int64_t ready0 = (2 * row0 + (S0 > 0 ? 0 : 1)) * words_[A0];
  int64_t ready1 = (2 * row1 + (S1 > 0 ? 0 : 1)) * words_[A1];
  const int64_t dready0 = 2 * drow0 * words_[A0], dready1 = 2 * drow1 * words_[A1];
  int k = 1;
  for (;; ++k) {
    if (m & req) {
      jump_steps_ += k - 1;
      return 0;
    }
    x += step;
    c += d;
    xrow += xrow_step;
    axis0 += daxis0;
    axis1 += daxis1;
    ready0 += dready0;
    ready1 += dready1;
    if (isGoal(x, c)) break;
    m = gatherAt(xrow, c.x());
    if (has_rules) {
      const uint32_t lo = m & layer_lo, hi = m & layer_hi;
      const bool quiet = (lo == 0 || lo == layer_lo) && (hi == 0 || hi == layer_hi);
      if (!quiet && tables_.forced(d_bit, m)) break;
    }
    if (!(m & sub0)) {
      const int q = straightQuickRowT<A0, S0>(c, axis0, ready0);
      if (q > 0 || (q < 0 && jumpStraightT<A0, S0>(c))) break;
    }
    if (!(m & sub1)) {
      const int q = straightQuickRowT<A1, S1>(c, axis1, ready1);
      if (q > 0 || (q < 0 && jumpStraightT<A1, S1>(c))) break;
    }
  }
  jump_steps_ += k;
  return k;
}

// Code = a0 * 12 + (s0 > 0) * 6 + a1 * 2 + (s1 > 0); pairs on one axis are not directions.
template <int Code>
constexpr GridSearch::PlanarFn GridSearch::planarEntry() {
  constexpr int a0 = Code / 12, s0 = (Code / 6) % 2 ? 1 : -1;
  constexpr int a1 = (Code / 2) % 3, s1 = Code % 2 ? 1 : -1;
  if constexpr (a0 == a1)
    return nullptr;
  else
    return &GridSearch::jumpPlanar<a0, s0, a1, s1>;
}

template <size_t... I>
std::array<GridSearch::PlanarFn, 36> GridSearch::planarTable(std::index_sequence<I...>) {
  return {planarEntry<static_cast<int>(I)>()...};
}

// 3-D diagonal: no forced neighbours (derived, tested), sub-jumps along its 3 axes, then its 3
// planar diagonals.
int GridSearch::jumpDiagonal(int64_t x, const Vec3i& c0, int d_bit, uint32_t m) {
  const DiagMove& dm = diag_move_[d_bit];
  const int64_t step = off_[d_bit];
  const Vec3i d = offset_[d_bit];
  Vec3i c = c0;
  const unsigned char* xrow = xRowBytes(c);
  const int64_t xrow_step = (d.z() * static_cast<int64_t>(pdims_.y()) + d.y()) * row_bytes_x_;
  for (int k = 1;; ++k) {
    if (m & dm.req) return 0;
    x += step;
    c += d;
    xrow += xrow_step;
    ++jump_steps_;
    if (isGoal(x, c)) return k;
    m = gatherAt(xrow, c.x());
    if (dm.has_rules && !tables_.quickNoForced(d_bit, m) && tables_.forced(d_bit, m)) return k;
    for (int i = 0; i < dm.n_sub; ++i) {
      if (m & dm.sub_req[i]) continue;
      const int sd = dm.sub[i];
      if (dm.sub_rank[i] == 1) {
        const int q = straightQuick(c, sd);
        if (q > 0 || (q < 0 && jumpStraight(c, sd))) return k;
      } else if ((this->*planar_fn_[sd])(x, c, sd, m)) {
        return k;
      }
    }
  }
}

void GridSearch::expandJps(int64_t v, const Vec3i& c, double g, int d) {
  const uint32_t m = gatherMaskBits(c);
  uint32_t succ;
  if (d == kCentreBit) {
    succ = ((1u << kNumBlockBits) - 1) & ~(1u << kCentreBit);  // start: every direction
  } else {
    succ = tables_.dir[d].natural;
    if (!tables_.quickNoForced(d, m)) succ |= tables_.forced(d, m);
  }
  // The jumps first, then the relaxations in the same order (the pushes are unchanged): each
  // jump point's table slot is prefetched while the following jumps run, since that probe
  // was the largest single stall of the search (perf, generated mazes).
  struct Found {
    int64_t to;
    int b, steps;
  };
  Found found[kNumBlockBits];
  int n_found = 0;
  for (; succ; succ &= succ - 1) {  // ascending bits: the order of the pushes is kept
    const int b = __builtin_ctz(succ);
    if (m & tables_.move_req[b]) continue;
    const int steps = jump(v, c, b, m);
    if (steps == 0) continue;
    const int64_t to = v + steps * off_[b];
    table_.prefetch(static_cast<uint32_t>(to));
    found[n_found++] = {to, b, steps};
  }
  for (int i = 0; i < n_found; ++i) {
    const Found& f = found[i];
    relax(v, f.to, g + f.steps * step_len_[f.b], f.b, c + f.steps * offset_[f.b]);
  }
}

GridSearch::Outcome GridSearch::search(int64_t start, const StopCondition& stop,
                                       int64_t max_expansions, int64_t* reached) {
  if (run_ >= (1u << 23)) {  // the stamp has 24 bits
    for (Node& n : nodes_) n.tag = 0;
    run_ = 0;
  }
  run_ += 2;  // open = run_, closed = run_ + 1; 0 = never seen
  heap_.clear();
  const auto cmp = [](const HeapEntry& a, const HeapEntry& b) {
    return heapWorse({a.f, a.g}, {b.f, b.g});
  };
  if (use_jps_) table_.clear();
  node(start) =
      Node{0.0, static_cast<uint32_t>(start), (run_ << 8) | static_cast<uint32_t>(kCentreBit)};
  const Vec3i sc = padCoords(start);
  heap_.push_back({heuristic(sc), 0.0, static_cast<uint32_t>(start), sc.x(), sc.y(), sc.z()});
  ++pushes_;
  int64_t local = 0;
  while (!heap_.empty()) {
    std::pop_heap(heap_.begin(), heap_.end(), cmp);
    const HeapEntry top = heap_.back();
    heap_.pop_back();
    const int64_t v = top.idx;
    Node& n = node(v);
    if ((n.tag >> 8) == run_ + 1 || top.g > n.g) continue;  // stale entry
    n.tag = ((run_ + 1) << 8) | (n.tag & 0xff);
    ++expansions_;
    ++local;
    if (use_jps_ && !heap_.empty()) table_.prefetch(heap_.front().idx);  // a likely next pop
    const Vec3i c(top.x, top.y, top.z);
    if (isGoal(v, c)) {
      *reached = v;
      return Outcome::kFound;
    }
    if (local % kStopCheckInterval == 0 && stop.shouldStop()) return Outcome::kStopped;
    if (max_expansions > 0 && local > max_expansions) return Outcome::kLimit;
    if (use_jps_)
      expandJps(v, c, n.g, static_cast<int>(n.tag & 0xff));  // by value: relax may rehash
    else
      expandAStar(v, c);
  }
  return Outcome::kExhausted;
}

Result<Path> GridSearch::plan(const Problem& problem, const StopCondition& stop,
                              const GridSearchParams& params) {
  using R = Result<Path>;
  Stopwatch watch;
  const Result<bool> check = checkProblem(problem);
  if (!check.ok()) return R::failureFrom(check);
  const std::string perr = params.validate();
  if (!perr.empty()) return R::failure(Status::kInvalidInput, perr);
  const VoxelGrid& map = *problem.map;
  const Vec3i pd = map.dims() + Vec3i::Constant(2);
  if (static_cast<double>(pd.x()) * pd.y() * pd.z() >=
      static_cast<double>(std::numeric_limits<uint32_t>::max()))
    return R::failure(Status::kInvalidInput, "map too large for grid search (32-bit indices)");
  buildGrid(map);
  const double setup_time = watch.seconds();
  expansions_ = pushes_ = jump_steps_ = 0;

  const Vec3i start_ijk = map.toIndex(problem.start.pos);
  const Vec3i goal_ijk = map.toIndex(problem.goal.pos);
  const int64_t start = padIndex(start_ijk);
  const double res = map.resolution();

  // Search 1: the goal voxel.
  goal_pad_ = goal_ijk + Vec3i::Ones();
  goal_index_ = padIndex(goal_ijk);
  heuristic_ = params.heuristic == "octile" ? HeuristicKind::kOctile : HeuristicKind::kEuclidean;
  target_ = goal_pad_.cast<double>();
  int searches = 1;
  int64_t reached = -1;
  Outcome out = search(start, stop, params.max_expansions, &reached);
  bool exact = true;

  // Search 2: any free voxel centre within the goal tolerance.
  if (out == Outcome::kExhausted && params.tolerance_fallback && problem.goal_tolerance > 0.0) {
    heuristic_ = HeuristicKind::kBall;
    target_ = (problem.goal.pos - map.origin()) / res + Vec3::Constant(0.5);
    tol_vox_ = problem.goal_tolerance / res;
    const int r = static_cast<int>(std::ceil(tol_vox_)) + 1;
    int goal_voxels = 0;
    for (int dz = -r; dz <= r; ++dz)
      for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx) {
          const Vec3i q = goal_ijk + Vec3i(dx, dy, dz);
          if (map.inBounds(q) && !map.occupied(q) && inBall(q + Vec3i::Ones())) ++goal_voxels;
        }
    if (goal_voxels > 0) {
      ++searches;
      exact = false;
      out = search(start, stop, params.max_expansions, &reached);
    }
  }

  std::map<std::string, double> stats;
  stats["expansions"] = static_cast<double>(expansions_);
  stats["pushes"] = static_cast<double>(pushes_);
  stats["searches"] = searches;
  stats["setup_time"] = setup_time;
  if (use_jps_) stats["jump_steps"] = static_cast<double>(jump_steps_);
  auto fail = [&](Status s, const std::string& msg) {
    R r = R::failure(s, msg);
    stats["time"] = watch.seconds();
    r.stats = stats;
    return r;
  };
  switch (out) {
    case Outcome::kFound:
      break;
    case Outcome::kStopped:
      return stop.cancelled() ? fail(Status::kCancelled, "grid search cancelled")
                              : fail(Status::kTimeout, "grid search deadline reached");
    case Outcome::kLimit:
      return fail(Status::kNoSolution, "grid search expansion limit reached");
    case Outcome::kExhausted: {
      std::ostringstream os;
      os << "no grid path from " << problem.start.pos.transpose() << " to within "
         << problem.goal_tolerance << " m of " << problem.goal.pos.transpose();
      return fail(Status::kNoSolution, os.str());
    }
  }

  std::vector<int64_t> nodes;
  for (int64_t v = reached;; v = node(v).parent) {
    nodes.push_back(v);
    if (v == start) break;
  }
  std::reverse(nodes.begin(), nodes.end());
  Path path;
  path.positions.push_back(problem.start.pos);
  for (int64_t v : nodes) path.positions.push_back(map.center(padCoords(v) - Vec3i::Ones()));
  if (exact) path.positions.push_back(problem.goal.pos);
  stats["grid_cost"] = node(reached).g * res;

  int64_t checks = 0;
  if (params.simplify) path = removeCollinear(path, kCollinearTol);
  if (params.shortcut) path = shortcutPath(path, map, &checks);
  stats["collision_checks"] = static_cast<double>(checks);
  stats["cost"] = path.length();
  stats["time"] = watch.seconds();
  return R::success(std::move(path), std::move(stats));
}

}  // namespace detail

namespace jps {
bool packOccupancyRow(const uint8_t* src, int n, uint64_t* out, PackPath path) {
  bool avx2 = false, sse2 = false;
  switch (path) {
    case PackPath::kAuto:
      avx2 = detail::hasAvx2();
#ifdef __SSE2__
      sse2 = true;
#endif
      break;
    case PackPath::kAvx2:
      if (!detail::hasAvx2()) return false;
      avx2 = true;
      break;
    case PackPath::kSse2:
#ifndef __SSE2__
      return false;
#endif
      sse2 = true;
      break;
    case PackPath::kScalar:
      break;
  }
  std::fill(out, out + (n + 63) / 64, 0ull);
  detail::packRow(src, n, out, avx2, sse2);
  return true;
}
}  // namespace jps

}  // namespace quadplan
