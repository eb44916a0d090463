// The maximum of the exact Euclidean distance transform without the transform: a bound from a
// 4x coarser grid caps the offsets, the x and y passes of a truncated separable transform run
// plane by plane (the plane's x-pass values stay in cache), and the z pass is a branch and
// bound on the maximum. Same integers as the full transform wherever it matters, hence the
// same maximum.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "quadplan/ecs/ecs_bits.h"
#include "quadplan/map/detail/column_bound.h"

namespace quadplan {
namespace ecs_detail {

namespace {
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define QP_ECS_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define QP_ECS_CLONES
#endif

// Offsets up to kMaxCap - 1 voxels per axis keep the sums below 2^15 (int16: a SIMD min in
// plain SSE2, 16 lanes per AVX2 register).
constexpr int kMaxCap = 100;
constexpr int kRun = detail::kColumnRun;  // z pass: runs of voxels of a plane

struct Scratch {
  std::vector<int16_t> g1;                // one plane of x-pass values
  std::vector<int16_t> g2;                // 2-D values of every plane
  std::vector<int16_t> row_min;           // per row of the plane: the minimum of g1
  std::vector<int16_t> row_max;           // per row of the plane: the maximum of g2
  std::vector<int16_t> never;             // one row of big values (see yPass)
  std::vector<uint8_t> changed, recompute;  // per row of the plane
  std::vector<int> changed_before;        // changed rows among rows 0..j-1
  std::vector<int16_t> run_min, run_max;  // per z-pass run
  std::vector<const int16_t*> planes, mins, maxs;  // per plane: its 2-D values and run stats
};

// x pass of plane k: g1[j nx + i] = d^2 for the distance d <= C from voxel (i, j) to the row's
// nearest occupied voxel, big beyond; row_min[j] = the row's minimum. Only the rows marked
// changed are computed (the others hold plane k - 1's equal values). Returns the plane's
// minimum. A row's occupied runs are found a word at a time (the padding bits are zero); the
// gap before each run and the run itself are written by one branch-free int16 loop
// (vectorised: 16 lanes with AVX2; a loop per run instead of a library fill, since the runs of
// mazes are a few voxels).
// o[i] for i in [from, to) = d^2 for the distance d = min(i - left, right - i) (0 from right on:
// the occupied run) if d <= C, else big. T = int16_t when every index fits: 16 lanes per AVX2
// operation instead of 8.
template <class T>
inline void fillGap(int16_t* o, int from, int to, int left, int right, int C, int16_t big) {
  const T l = static_cast<T>(left), r = static_cast<T>(right), cap = static_cast<T>(C + 1),
          c = static_cast<T>(C);
  for (int i = from; i < to; ++i) {
    const T x = static_cast<T>(i);
    T d = x - l < r - x ? static_cast<T>(x - l) : static_cast<T>(r - x);
    d = d < 0 ? T{0} : d;
    d = d < cap ? d : cap;
    o[i] = d <= c ? static_cast<int16_t>(d * d) : big;
  }
}

QP_ECS_CLONES int16_t xPass(const BitGrid& g, int k, const uint8_t* changed, int C,
                            int16_t big, int16_t* g1, int16_t* row_min) {
  const int nx = g.dims.x(), ny = g.dims.y(), words = g.words;
  // Beyond C + 1 voxels every distance reads as big: a missing occupied voxel is put there.
  const int none = C + 2;
  // Rows longer than int16 arithmetic allows (beyond 3.2 km at 0.1 m) take int lanes.
  const bool narrow = nx + 2 * none < std::numeric_limits<int16_t>::max();
  auto fill = [C, big, narrow](int16_t* o, int from, int to, int left, int right) {
    if (narrow)
      fillGap<int16_t>(o, from, to, left, right, C, big);
    else
      fillGap<int>(o, from, to, left, right, C, big);
  };
  for (int j = 0; j < ny; ++j) {
    if (!changed[j]) continue;  // the row of plane k - 1: same bits, same values
    const uint64_t* row = g.row(j, k);
    int16_t* out = g1 + static_cast<int64_t>(j) * nx;
    int w = 0;
    while (w < words && row[w] == 0) ++w;
    if (w == words) {  // no occupied voxel in the row
      for (int i = 0; i < nx; ++i) out[i] = big;
      row_min[j] = big;
      continue;
    }
    int prev = -none;  // last occupied voxel so far
    int i = w << 6;
    while (true) {
      // u = first occupied voxel at or after i, e = first free one after u
      int wu = i >> 6;
      uint64_t m = row[wu] & (~uint64_t{0} << (i & 63));
      while (!m && ++wu < words) m = row[wu];
      if (!m) break;
      const int u = (wu << 6) + __builtin_ctzll(m);
      int e = nx;
      if (u + 1 < nx) {
        int we = (u + 1) >> 6;
        uint64_t f = ~row[we] & (~uint64_t{0} << ((u + 1) & 63));
        while (!f && ++we < words) f = ~row[we];
        if (f) e = std::min(nx, (we << 6) + __builtin_ctzll(f));
      }
      fill(out, std::max(prev + 1, 0), e, prev, u);
      prev = e - 1;
      i = e;
      if (i >= nx) break;
    }
    fill(out, std::max(prev + 1, 0), nx, prev, nx - 1 + none);
    int16_t lo = out[0];
    for (int t = 1; t < nx; ++t) lo = out[t] < lo ? out[t] : lo;
    row_min[j] = lo;
  }
  return *std::min_element(row_min, row_min + ny);
}

// y pass of one plane, row by row: g2 = min over |d| <= C of g1(row j + d) + d^2, stopping once
// d^2 reaches the row's largest value (no farther row can lower any voxel of it) or no row of
// the plane can lower it at this offset (plane_min + d^2 reaches it: an empty plane, the sky of
// real windows, costs one comparison per row). Two offsets per sweep of the row (four source
// rows, one load, store and maximum of the row instead of two). An offset row that cannot
// lower the row (outside the plane, or its minimum + d^2 reaches the row's largest value) is
// replaced by `never`, a row of big values, which lowers nothing (big + d^2 > big >= every
// value). Integer arithmetic: every clone gives the same values.
// Rows not marked are copied from `prev` (plane k - 1's result, see maxTruncated); row_max[j]
// is set to the largest value of each computed row.
QP_ECS_CLONES void yPass(const int16_t* g1, const int16_t* row_min, int16_t plane_min,
                         const int16_t* never, const uint8_t* recompute, const int16_t* prev,
                         int16_t* g2, int16_t* row_max, int nx, int ny, int C) {
  for (int j = 0; j < ny; ++j) {
    const int16_t* src = g1 + static_cast<int64_t>(j) * nx;
    int16_t* dst = g2 + static_cast<int64_t>(j) * nx;
    if (!recompute[j]) {
      std::copy(prev + static_cast<int64_t>(j) * nx, prev + static_cast<int64_t>(j + 1) * nx, dst);
      continue;
    }
    int16_t m = 0;
    for (int i = 0; i < nx; ++i) {
      dst[i] = src[i];
      m = src[i] > m ? src[i] : m;
    }
    auto source = [&](int d, int side, int16_t dd, int16_t top) -> const int16_t* {
      const int r = j + side * d;
      if (d > C || r < 0 || r >= ny || row_min[r] + dd >= top) return nullptr;
      return src + static_cast<int64_t>(side) * d * nx;
    };
    for (int d = 1; d <= C && d * d < m; d += 2) {
      if (plane_min + d * d >= m) break;
      if (j - d < 0 && j + d >= ny) break;  // no row left on either side
      const int16_t d1 = static_cast<int16_t>(d * d), d2 = static_cast<int16_t>((d + 1) * (d + 1));
      const int16_t* a = source(d, -1, d1, m);
      const int16_t* b = source(d, 1, d1, m);
      const int16_t* c = source(d + 1, -1, d2, m);
      const int16_t* e = source(d + 1, 1, d2, m);
      if (!a && !b && !c && !e) continue;
      a = a ? a : never;
      b = b ? b : never;
      c = c ? c : never;
      e = e ? e : never;
      int16_t mx = 0;
      for (int i = 0; i < nx; ++i) {  // vectorised
        const int16_t va = static_cast<int16_t>(a[i] + d1), vb = static_cast<int16_t>(b[i] + d1);
        const int16_t vc = static_cast<int16_t>(c[i] + d2), ve = static_cast<int16_t>(e[i] + d2);
        int16_t v = va < vb ? va : vb;
        const int16_t w = vc < ve ? vc : ve;
        v = v < w ? v : w;
        v = v < dst[i] ? v : dst[i];
        dst[i] = v;
        mx = v > mx ? v : mx;
      }
      m = mx;
    }
    // m is the row's largest value unless the loop stopped on d (d^2 >= m: then m still is)
    row_max[j] = m;
  }
}

// Minimum and maximum of each run of kRun voxels of a plane (the last one may be shorter).
QP_ECS_CLONES void runStats(const int16_t* g2, int64_t plane, int16_t* mins, int16_t* maxs) {
  for (int64_t c0 = 0, r = 0; c0 < plane; c0 += kRun, ++r) {
    const int n = static_cast<int>(std::min<int64_t>(kRun, plane - c0));
    int16_t lo = g2[c0], hi = 0;
    for (int i = 0; i < n; ++i) {
      lo = g2[c0 + i] < lo ? g2[c0 + i] : lo;
      hi = g2[c0 + i] > hi ? g2[c0 + i] : hi;
    }
    mins[r] = lo;
    maxs[r] = hi;
  }
}

// Run r of plane k (n voxels from off) through the shared branch and bound; planes[k] /
// mins[k]: plane k's 2-D values and run minima.
QP_ECS_CLONES int evaluateRun(const int16_t* const* planes, const int16_t* const* mins,
                              int64_t off, int64_t r, int n, int k, int nz, int best) {
  return detail::maxOverRunColumns([&](int kk) { return planes[kk] + off; },
                                   [&](int kk) { return mins[kk][r]; }, n, k, nz, best);
}

// max over voxels of the squared distance to the nearest occupied voxel, exact when it is
// <= C^2 (the caller's bound proves it is): the x pass caps at C voxels, the y pass adds
// offsets up to C, the z pass is a branch and bound (D <= g2, so a run whose largest g2 is not
// above the best value so far is skipped).
int64_t maxTruncated(const BitGrid& g, int C) {
  const int nx = g.dims.x(), ny = g.dims.y(), nz = g.dims.z();
  const int64_t plane = static_cast<int64_t>(nx) * ny;
  const int16_t big = static_cast<int16_t>(C * C + 1);  // "farther than the cap"
  // Kept per thread (2 MB for a 10^6-voxel map): fresh vectors cost a page fault per 4 kB on
  // every call. Every element read is written first.
  thread_local Scratch s;
  s.g1.resize(static_cast<size_t>(plane));
  s.g2.resize(static_cast<size_t>(plane * nz));
  s.row_min.resize(static_cast<size_t>(ny));
  s.row_max.resize(static_cast<size_t>(ny));
  s.never.assign(static_cast<size_t>(nx), big);
  s.changed.resize(static_cast<size_t>(ny));
  s.recompute.resize(static_cast<size_t>(ny));
  s.changed_before.resize(static_cast<size_t>(ny) + 1);
  const int64_t runs = (plane + kRun - 1) / kRun;
  s.run_min.resize(static_cast<size_t>(runs * nz));
  s.run_max.resize(static_cast<size_t>(runs * nz));
  s.planes.resize(static_cast<size_t>(nz));
  s.mins.resize(static_cast<size_t>(nz));
  s.maxs.resize(static_cast<size_t>(nz));
  // Planes are computed in order and reuse plane k - 1 where its rows are equal (mazes: walls
  // through the whole height, every plane the same; real windows: the sky). An unchanged row
  // has the same x-pass values; a 2-D row j is plane k - 1's when no row within D of it
  // changed, D = min(C, floor(sqrt(its largest value M))): farther rows add more than M to
  // every lane, so they lowered no lane before and lower none now. A plane with no changed row
  // is plane k - 1 (same storage).
  for (int k = 0; k < nz; ++k) {
    int changed = 0;
    for (int j = 0; j < ny; ++j) {
      const bool c = k == 0 || !std::equal(g.row(j, k), g.row(j, k) + g.words, g.row(j, k - 1));
      s.changed[static_cast<size_t>(j)] = c;
      s.changed_before[static_cast<size_t>(j) + 1] = s.changed_before[static_cast<size_t>(j)] + c;
      changed += c;
    }
    if (changed == 0) {
      s.planes[k] = s.planes[k - 1];
      s.mins[k] = s.mins[k - 1];
      s.maxs[k] = s.maxs[k - 1];
      continue;
    }
    int16_t* g2k = &s.g2[static_cast<size_t>(k * plane)];
    s.planes[k] = g2k;
    s.mins[k] = &s.run_min[static_cast<size_t>(k * runs)];
    s.maxs[k] = &s.run_max[static_cast<size_t>(k * runs)];
    const int16_t plane_min = xPass(g, k, s.changed.data(), C, big, s.g1.data(), s.row_min.data());
    for (int j = 0; j < ny; ++j) {
      bool again = true;
      if (k > 0) {
        int d = static_cast<int>(std::sqrt(static_cast<double>(s.row_max[static_cast<size_t>(j)])));
        while (d * d > s.row_max[static_cast<size_t>(j)]) --d;
        while ((d + 1) * (d + 1) <= s.row_max[static_cast<size_t>(j)]) ++d;
        d = std::min(d, C);
        const int lo = std::max(0, j - d), hi = std::min(ny - 1, j + d);
        again = s.changed_before[static_cast<size_t>(hi) + 1] != s.changed_before[static_cast<size_t>(lo)];
      }
      s.recompute[static_cast<size_t>(j)] = again;
    }
    yPass(s.g1.data(), s.row_min.data(), plane_min, s.never.data(), s.recompute.data(),
          k > 0 ? s.planes[k - 1] : nullptr, g2k, s.row_max.data(), nx, ny, C);
    runStats(g2k, plane, &s.run_min[static_cast<size_t>(k * runs)],
             &s.run_max[static_cast<size_t>(k * runs)]);
  }
  // Start from the run holding the largest 2-D value: usually at or next to the maximum, so
  // the bound is tight from the first run on.
  int top_k = 0;
  int64_t top_r = 0;
  for (int k = 0; k < nz; ++k)
    for (int64_t r = 0; r < runs; ++r)
      if (s.maxs[k][r] > s.maxs[top_k][top_r]) {
        top_k = k;
        top_r = r;
      }
  auto evaluate = [&](int k, int64_t r, int best) {
    const int n = static_cast<int>(std::min<int64_t>(kRun, plane - r * kRun));
    return evaluateRun(s.planes.data(), s.mins.data(), r * kRun, r, n, k, nz, best);
  };
  int best = evaluate(top_k, top_r, 0);
  for (int k = 0; k < nz; ++k)
    for (int64_t r = 0; r < runs; ++r)
      if (s.maxs[k][r] > best) best = evaluate(k, r, best);
  return best;
}

// The full exact transform (caps beyond kMaxCap voxels: nearly empty very large boxes).
int64_t maxFullTransform(const BitGrid& g) {
  GridSpec spec;
  spec.origin = Vec3::Zero();
  spec.resolution = 1.0;
  spec.size = g.dims.cast<double>();
  VoxelGrid v = VoxelGrid::create(spec).value;
  for (int k = 0; k < g.dims.z(); ++k)
    for (int j = 0; j < g.dims.y(); ++j)
      for (int i = 0; i < g.dims.x(); ++i)
        if (g.occupied(i, j, k)) v.setOccupied(Vec3i(i, j, k));
  const std::vector<float> d = v.squaredDistanceField();
  return static_cast<int64_t>(*std::max_element(d.begin(), d.end()));
}

// 4x coarser grid: a cell is occupied when any of its voxels is.
constexpr int kFactor = 4;
void coarsen(const BitGrid& g, BitGrid* c) {
  const Vec3i cn = (g.dims + Vec3i::Constant(kFactor - 1)) / kFactor;
  c->reset(cn);
  std::vector<uint64_t> acc(static_cast<size_t>(g.words));
  for (int kc = 0; kc < cn.z(); ++kc)
    for (int jc = 0; jc < cn.y(); ++jc) {
      std::fill(acc.begin(), acc.end(), 0);
      for (int k = kc * kFactor; k < std::min(kc * kFactor + kFactor, g.dims.z()); ++k)
        for (int j = jc * kFactor; j < std::min(jc * kFactor + kFactor, g.dims.y()); ++j) {
          const uint64_t* row = g.row(j, k);
          for (int w = 0; w < g.words; ++w) acc[w] |= row[w];
        }
      for (int ic = 0; ic < cn.x(); ++ic)  // 64 is a multiple of kFactor: no cell straddles words
        if ((acc[(ic * kFactor) >> 6] >> ((ic * kFactor) & 63)) & ((1u << kFactor) - 1))
          c->set(ic, jc, kc);
    }
}

// The maximum, given that some voxel is occupied. Its bound: the grid's diagonal (no distance
// exceeds it) for a coarse grid that small, else from the coarser grid: a voxel p in cell P
// whose nearest occupied cell Q is Dc cells away has an occupied voxel within
// kFactor Dc + sqrt(3) (kFactor - 1) voxels (the centres' offsets inside P and Q).
int64_t maxSquared(const BitGrid& g, bool finest) {
  const double diagonal = g.dims.cast<double>().norm();
  double bound;
  if (!finest && std::ceil(diagonal) < kMaxCap - 1) {
    bound = std::ceil(diagonal);
  } else {
    BitGrid coarse;
    coarsen(g, &coarse);
    bound = kFactor * std::sqrt(static_cast<double>(maxSquared(coarse, false))) +
            std::sqrt(3.0) * (kFactor - 1);
  }
  if (!(bound < kMaxCap - 1)) return maxFullTransform(g);
  return maxTruncated(g, static_cast<int>(std::ceil(bound)));
}
}  // namespace

int64_t maxFreeSquared(const BitGrid& g) {
  if (std::none_of(g.bits.begin(), g.bits.end(), [](uint64_t w) { return w != 0; })) return -1;
  return maxSquared(g, true);
}

}  // namespace ecs_detail
}  // namespace quadplan
