#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include "quadplan/map/detail/column_bound.h"
#include "quadplan/map/voxel_grid.h"

namespace quadplan {

namespace {
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define QP_AVX2_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define QP_AVX2_CLONES
#endif
// Voxels; keeps squared values (+ offsets) below 2^15: int16 has a SIMD min in plain SSE2.
constexpr int kMaxCap = 100;

// x pass: squared distance to the nearest occupied voxel of the row, C voxels at most (`big`
// beyond). Occupied voxels are found 8 bytes at a time; each gap between two of them is filled
// by one branch-free (vectorised) loop.
// Cloned for AVX2 like the y pass: the gap fill is most of its instructions.
QP_AVX2_CLONES void rowPass(const VoxelGrid& grid, int C, int16_t big, int16_t* out_all) {
  const Vec3i& n = grid.dims();
  const int nx = n.x();
  const int64_t total = static_cast<int64_t>(nx) * n.y() * n.z();
  const std::vector<uint8_t>& occ = grid.data();
  constexpr int kNone = 1 << 20;  // sentinel distance to a missing occupied voxel
  const int cap = C + 1;
  auto fill = [cap, C, big](int16_t* out, int from, int to, int left, int right) {
    for (int i = from; i < to; ++i) {
      int d = std::min(i - left, right - i);
      d = std::min(d, cap);
      out[i] = d <= C ? static_cast<int16_t>(d * d) : big;
    }
  };
  // Run ends found 8 bytes at a time (bytes are 0 or 1, VoxelGrid's invariant; little-endian
  // byte order for the ctz): no branch per voxel, which mispredicts at every run end on
  // cluttered maps.
  constexpr uint64_t kLow = 0x0101010101010101ull;
  auto firstSet = [](uint64_t m) { return __builtin_ctzll(m) >> 3; };
  for (int64_t row = 0; row < total; row += nx) {
    const uint8_t* o = &occ[row];
    int16_t* out = out_all + row;
    int prev = -kNone;  // last occupied index
    int u = 0;
    while (true) {
      // u = first occupied voxel at or after u (nx if none)
      for (;; u += 8) {
        if (u + 8 > nx) {
          while (u < nx && !o[u]) ++u;
          break;
        }
        uint64_t w;
        std::memcpy(&w, o + u, sizeof w);
        if (w & kLow) {
          u += firstSet(w & kLow);
          break;
        }
      }
      if (u >= nx) break;
      fill(out, std::max(prev + 1, 0), u, prev, u);
      // e = first free voxel after the run of occupied voxels starting at u
      int e = u + 1;
      for (;; e += 8) {
        if (e + 8 > nx) {
          while (e < nx && o[e]) ++e;
          break;
        }
        uint64_t w;
        std::memcpy(&w, o + e, sizeof w);
        if (~w & kLow) {
          e += firstSet(~w & kLow);
          break;
        }
      }
      std::fill(out + u, out + e, int16_t{0});
      u = e;
      prev = u - 1;
    }
    fill(out, std::max(prev + 1, 0), nx, prev, nx - 1 + kNone);
  }
}

// Squared distance in voxel units to the nearest occupied voxel, exact up to Csq (offsets up to
// C voxels per axis), `big` beyond.
std::vector<int16_t> truncatedSquaredVoxels(const VoxelGrid& grid, int C, int Csq, int16_t big) {
  const Vec3i& n = grid.dims();
  const int nx = n.x(), ny = n.y(), nz = n.z();
  const int64_t plane = static_cast<int64_t>(nx) * ny, total = plane * nz;
  std::vector<int16_t> a(static_cast<size_t>(total)), b(static_cast<size_t>(total));
  rowPass(grid, C, big, a.data());
  auto pass = [&](const std::vector<int16_t>& in, std::vector<int16_t>& out, int count,
                  int64_t stride, int64_t len, int64_t outer, int64_t outer_stride) {
    for (int64_t o = 0; o < outer; ++o) {
      const int64_t base = o * outer_stride;
      for (int c = 0; c < count; ++c) {
        int16_t* dst = &out[base + c * stride];
        const int16_t* src0 = &in[base + c * stride];
        std::copy(src0, src0 + len, dst);
        for (int d = 1; d <= C; ++d) {
          const int16_t dd = static_cast<int16_t>(d * d);
          for (int sgn : {-1, 1}) {
            const int cc = c + sgn * d;
            if (cc < 0 || cc >= count) continue;
            const int16_t* src = &in[base + cc * stride];
            for (int64_t i = 0; i < len; ++i) {
              const int16_t v = static_cast<int16_t>(src[i] + dd);
              dst[i] = v < dst[i] ? v : dst[i];
            }
          }
        }
        for (int64_t i = 0; i < len; ++i) dst[i] = dst[i] < big ? dst[i] : big;
      }
    }
  };
  pass(a, b, ny, nx, nx, nz, plane);  // y: rows of one plane
  pass(b, a, nz, plane, plane, 1, 0);  // z: whole planes
  return a;
}

// y pass of maxTruncatedSquared, row by row inside each plane: g2 = min over |d| <= C of
// g1(row j + d) + d^2, stopping once d^2 reaches the row's largest value (no farther offset can
// lower any voxel of it), and skipping an offset row whose smallest value + d^2 reaches it (it
// lowers no voxel either: open space, e.g. the sky of real windows, is skipped row by row
// instead of voxel by voxel). The bulk of the ECS time on dense maps: cloned for AVX2 (16 int16
// lanes instead of SSE2's 8; integer arithmetic, so every clone gives the same values), picked
// at load time.
QP_AVX2_CLONES void yPassEarlyExit(const int16_t* g1, int16_t* g2, int nx, int ny, int nz,
                                   int C) {
  const int64_t plane = static_cast<int64_t>(nx) * ny;
  std::vector<int16_t> row_min(static_cast<size_t>(ny) * nz);
  for (int64_t r = 0; r < static_cast<int64_t>(ny) * nz; ++r) {
    const int16_t* src = g1 + r * nx;
    int16_t m = src[0];
    for (int i = 1; i < nx; ++i) m = src[i] < m ? src[i] : m;
    row_min[r] = m;
  }
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j) {
      const int64_t base = k * plane + static_cast<int64_t>(j) * nx;
      const int16_t* mins = &row_min[static_cast<size_t>(k) * ny];
      const int16_t* src = g1 + base;
      int16_t* dst = g2 + base;
      int16_t row_max = 0;
      for (int i = 0; i < nx; ++i) {
        dst[i] = src[i];
        row_max = std::max(row_max, src[i]);
      }
      for (int d = 1; d <= C && d * d < row_max; ++d) {
        if (j - d < 0 && j + d >= ny) break;  // no row left on either side
        const int16_t dd = static_cast<int16_t>(d * d);
        const int16_t* lo =
            j - d >= 0 && mins[j - d] + dd < row_max ? src - static_cast<int64_t>(d) * nx : nullptr;
        const int16_t* hi =
            j + d < ny && mins[j + d] + dd < row_max ? src + static_cast<int64_t>(d) * nx : nullptr;
        int16_t m = 0;
        if (lo && hi) {
          for (int i = 0; i < nx; ++i) {
            const int16_t a = static_cast<int16_t>(lo[i] + dd);
            const int16_t b = static_cast<int16_t>(hi[i] + dd);
            int16_t v = a < b ? a : b;
            v = v < dst[i] ? v : dst[i];
            dst[i] = v;
            m = v > m ? v : m;
          }
        } else if (lo || hi) {
          const int16_t* o = lo ? lo : hi;
          for (int i = 0; i < nx; ++i) {
            const int16_t a = static_cast<int16_t>(o[i] + dd);
            const int16_t v = a < dst[i] ? a : dst[i];
            dst[i] = v;
            m = v > m ? v : m;
          }
        } else {
          continue;  // neither offset row lowers any voxel of this row
        }
        row_max = m;
      }
    }
}

// The n voxels idx.. of plane k through the shared branch and bound; run_min[dz * runs] is
// the same run's minimum in plane k + dz.
constexpr int kRun = detail::kColumnRun;
QP_AVX2_CLONES int evaluateRun(const int16_t* g2, const int16_t* run_min, int64_t runs,
                               int64_t idx, int n, int k, int nz, int64_t plane, int best) {
  return detail::maxOverRunColumns([&](int kk) { return g2 + idx + (kk - k) * plane; },
                                   [&](int kk) { return run_min[(kk - k) * runs]; }, n, k, nz,
                                   best);
}

// max over voxels of the squared distance (voxel units) to the nearest occupied voxel, exact
// when it is <= Csq (the caller's cap proves it is). Only the maximum is needed, so after the
// x pass (rows) and the y pass (2-D distances per z plane, G2) the z pass is a branch and bound:
// D2(v) = min_dz G2(v + dz e_z) + dz^2 <= G2(v), so only voxels with G2 above the best value so
// far are evaluated, each stopping as soon as its running minimum falls to the best value or
// dz^2 reaches it. On generated maps that is a few thousand voxels instead of a full pass (on
// mazes, whose walls are vertical, G2 is nearly the 3-D distance already). The y pass stops per
// row once d^2 reaches the row's largest value (no farther offset can lower any voxel), which
// on cluttered maps is well below C.
int maxTruncatedSquared(const VoxelGrid& grid, int C, int16_t big) {
  const Vec3i& n = grid.dims();
  const int nx = n.x(), ny = n.y(), nz = n.z();
  const int64_t plane = static_cast<int64_t>(nx) * ny, total = plane * nz;
  // Scratch kept per thread (4 MB for a 10^6-voxel map): fresh vectors cost a memset and a
  // page fault per 4 kB on every call, about a tenth of the ECS. Every element is written by
  // the x and y passes before it is read.
  thread_local std::vector<int16_t> g1, g2;
  if (g1.size() < static_cast<size_t>(total)) {
    g1.resize(static_cast<size_t>(total));
    g2.resize(static_cast<size_t>(total));
  }
  rowPass(grid, C, big, g1.data());
  yPassEarlyExit(g1.data(), g2.data(), nx, ny, nz, C);
  // z pass, branch and bound on the maximum (g2 <= big everywhere: the x pass caps at big and
  // the y pass only lowers values), over runs of kRun voxels along x inside a plane (a run
  // never crosses planes: one k for all lanes); per run its minimum and maximum G2 first.
  const int64_t runs = (plane + kRun - 1) / kRun;
  thread_local std::vector<int16_t> run_min, run_max;
  run_min.resize(static_cast<size_t>(runs * nz));
  run_max.resize(static_cast<size_t>(runs * nz));
  int16_t top = 0;
  int64_t top_run = 0;
  for (int k = 0; k < nz; ++k)
    for (int64_t r = 0; r < runs; ++r) {
      const int64_t c0 = k * plane + r * kRun;
      const int n = static_cast<int>(std::min<int64_t>(kRun, (k + 1) * plane - c0));
      int16_t lo = g2[c0], hi = 0;
      for (int i = 0; i < n; ++i) {  // vectorised
        lo = g2[c0 + i] < lo ? g2[c0 + i] : lo;
        hi = g2[c0 + i] > hi ? g2[c0 + i] : hi;
      }
      run_min[k * runs + r] = lo;
      run_max[k * runs + r] = hi;
      if (hi > top) {
        top = hi;
        top_run = k * runs + r;
      }
    }
  auto evaluate = [&](int64_t run_index, int best) {
    const int k = static_cast<int>(run_index / runs);
    const int64_t c0 = k * plane + (run_index % runs) * kRun;
    const int n = static_cast<int>(std::min<int64_t>(kRun, (k + 1) * plane - c0));
    return evaluateRun(g2.data(), &run_min[run_index], runs, c0, n, k, nz, plane, best);
  };
  // Start from the run holding the largest G2 value: usually at or next to the maximum, so the
  // bound is tight from the first run on; a run whose largest G2 is not above best is skipped
  // (D2 <= G2).
  int best = evaluate(top_run, 0);
  for (int64_t r = 0; r < runs * nz; ++r)
    if (run_max[r] > best) best = evaluate(r, best);
  return best;
}
}  // namespace

std::vector<float> truncatedDistanceField(const VoxelGrid& grid, double max_distance) {
  const double cap_voxels = max_distance / grid.resolution();
  if (!(cap_voxels < kMaxCap)) return grid.distanceField();
  // Offsets up to C voxels per axis, squared distances exact up to Csq (slightly generous so
  // 0.6 / 0.1 = 5.999... still means 6 voxels).
  const double cv = std::max(0.0, cap_voxels) * (1.0 + 1e-9);
  const int C = static_cast<int>(std::floor(cv));
  const int Csq = static_cast<int>(std::floor(cv * cv));
  const int16_t big = static_cast<int16_t>(Csq + 1);  // "farther than the cap"
  const std::vector<int16_t> a = truncatedSquaredVoxels(grid, C, Csq, big);
  std::vector<float> table(static_cast<size_t>(big) + 1);
  const float res = static_cast<float>(grid.resolution());
  for (int v = 0; v < big; ++v) table[v] = std::sqrt(static_cast<float>(v)) * res;
  table[big] = std::numeric_limits<float>::infinity();
  std::vector<float> dist(a.size());
  for (size_t i = 0; i < a.size(); ++i) dist[i] = table[a[i]];
  return dist;
}

double maxFreeDistance(const VoxelGrid& grid) {
  const Vec3i& n = grid.dims();
  const std::vector<uint8_t>& occ = grid.data();
  // Upper bound from a grid kFactor times coarser (a cell is occupied if any of its voxels
  // is): a voxel p in cell P whose nearest occupied cell Q is Dc cells away has an occupied
  // voxel within kFactor * Dc + sqrt(3) (kFactor - 1) voxels (centre offsets inside P and Q),
  // so the truncated transform with that cap is exact everywhere, and costs O(cap) per voxel
  // instead of the full transform's larger constant.
  constexpr int kFactor = 4;
  GridSpec coarse_spec = grid.spec();
  coarse_spec.resolution *= kFactor;
  const Vec3i cn = (n + Vec3i::Constant(kFactor - 1)) / kFactor;
  coarse_spec.size = cn.cast<double>() * coarse_spec.resolution;
  auto coarse = VoxelGrid::create(coarse_spec);
  if (!coarse.ok()) {
    const std::vector<float> d = grid.squaredDistanceField();
    const float m = d.empty() ? 0.0f : *std::max_element(d.begin(), d.end());
    return std::sqrt(static_cast<double>(m)) * grid.resolution();
  }
  // Coarse occupancy: OR of each fine row into its coarse row, then one setOccupied per cell.
  bool any = false;
  std::vector<uint8_t> crow(static_cast<size_t>(cn.x()));
  for (int k = 0; k < n.z(); k += kFactor)
    for (int j = 0; j < n.y(); j += kFactor) {
      std::fill(crow.begin(), crow.end(), 0);
      for (int kk = k; kk < std::min(k + kFactor, n.z()); ++kk)
        for (int jj = j; jj < std::min(j + kFactor, n.y()); ++jj) {
          const uint8_t* row = &occ[(static_cast<int64_t>(kk) * n.y() + jj) * n.x()];
          int i = 0;
          for (; i + kFactor <= n.x(); i += kFactor) {  // one coarse cell = 4 bytes
            uint32_t w;
            std::memcpy(&w, row + i, sizeof w);
            crow[i / kFactor] |= w != 0;
          }
          for (; i < n.x(); ++i) crow[i / kFactor] |= row[i];
        }
      for (int c = 0; c < cn.x(); ++c)
        if (crow[c]) {
          coarse.value.setOccupied(Vec3i(c, j / kFactor, k / kFactor));
          any = true;
        }
    }
  if (!any) return std::numeric_limits<double>::infinity();
  // Largest coarse distance: the same pruned transform, capped at the coarse grid's diagonal
  // (no distance exceeds it, so the cap is exact); the full transform for very long grids.
  const int c_cap = static_cast<int>(std::ceil(cn.cast<double>().norm()));
  double dc_max;
  if (c_cap < kMaxCap - 1) {
    dc_max = std::sqrt(static_cast<double>(
        maxTruncatedSquared(coarse.value, c_cap, static_cast<int16_t>(c_cap * c_cap + 1))));
  } else {
    const std::vector<float> dc = coarse.value.squaredDistanceField();
    dc_max = std::sqrt(static_cast<double>(*std::max_element(dc.begin(), dc.end())));
  }
  const double bound = kFactor * dc_max + std::sqrt(3.0) * (kFactor - 1);
  float best_sq = 0.0f;
  if (bound < kMaxCap - 1) {
    const int C = static_cast<int>(std::ceil(bound));
    const int Csq = C * C;
    best_sq = static_cast<float>(maxTruncatedSquared(grid, C, static_cast<int16_t>(Csq + 1)));
  } else {
    const std::vector<float> d = grid.squaredDistanceField();
    best_sq = *std::max_element(d.begin(), d.end());
  }
  return std::sqrt(static_cast<double>(best_sq)) * grid.resolution();
}

}  // namespace quadplan
