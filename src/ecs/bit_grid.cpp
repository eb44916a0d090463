#include <algorithm>
#include <cmath>
#include <cstring>

#include "quadplan/ecs/ecs_bits.h"

namespace quadplan {
namespace ecs_detail {

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
// popcnt comes with the AVX2 clone; the default clone counts bits in software.
#define QP_ECS_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define QP_ECS_CLONES
#endif

void BitGrid::reset(const Vec3i& d) {
  dims = d;
  words = (d.x() + 63) / 64;
  bits.assign(static_cast<size_t>(words) * d.y() * d.z(), 0);
}

void voxelise(const std::vector<Vec3>& points, const GridSpec& spec, BitGrid* out,
              InsertStats* stats) {
  const GridSpec s = spec.wholeVoxels();
  Vec3i dims;
  for (int a = 0; a < 3; ++a)
    dims(a) = static_cast<int>(std::lround(s.size(a) / s.resolution));  // whole voxels
  out->reset(dims);
  InsertStats st;
  // VoxelGrid::insertPoints' arithmetic (floor((p - origin) / resolution), the bounds test on
  // the quotient), so the same voxels and counts. A point that passes the bounds test is
  // finite (a NaN fails every comparison, an infinite coordinate one of them), so finiteness
  // is only asked of the points outside.
  const Vec3 n = dims.cast<double>();
  for (const Vec3& p : points) {
    const Vec3 q = (p - s.origin) / s.resolution;
    if (q.x() >= 0 && q.y() >= 0 && q.z() >= 0 && q.x() < n.x() && q.y() < n.y() &&
        q.z() < n.z()) {
      // truncation = floor for q >= 0
      out->set(static_cast<int>(q.x()), static_cast<int>(q.y()), static_cast<int>(q.z()));
      ++st.inserted;
    } else if (!p.allFinite()) {
      ++st.non_finite;
    } else {
      ++st.outside;
    }
  }
  if (stats) *stats = st;
}

void fromVoxelGrid(const VoxelGrid& grid, BitGrid* out) {
  out->reset(grid.dims());
  const int nx = grid.dims().x();
  const int64_t rows = static_cast<int64_t>(grid.dims().y()) * grid.dims().z();
  const uint8_t* occ = grid.data().data();
  for (int64_t r = 0; r < rows; ++r) {
    const uint8_t* o = occ + r * nx;
    uint64_t* w = &out->bits[static_cast<size_t>(r) * out->words];
    int i = 0;
    // 8 bytes (each 0 or 1, VoxelGrid's invariant) to 8 bits by one multiplication: byte b
    // lands in bit 56 + b.
    for (; i + 8 <= nx; i += 8) {
      uint64_t v;
      std::memcpy(&v, o + i, sizeof v);
      w[i >> 6] |= ((v * 0x0102040810204080ull) >> 56) << (i & 63);
    }
    for (; i < nx; ++i) w[i >> 6] |= static_cast<uint64_t>(o[i] != 0) << (i & 63);
  }
}

QP_ECS_CLONES void countSurface(const BitGrid& g, int64_t* occupied, int64_t* surface) {
  const int nx = g.dims.x(), ny = g.dims.y(), nz = g.dims.z(), W = g.words;
  // Out-of-box neighbours read as occupied (never free): a row of ones above/below the box,
  // a one left of voxel 0 and in the padding bits right of voxel nx - 1.
  const std::vector<uint64_t> ones(static_cast<size_t>(W), ~uint64_t{0});
  std::vector<uint64_t> pad(static_cast<size_t>(W), 0);
  if (nx % 64) pad[W - 1] = ~uint64_t{0} << (nx % 64);
  int64_t occ = 0, surf = 0;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j) {
      const uint64_t* o = g.row(j, k);
      const uint64_t* ym = j > 0 ? g.row(j - 1, k) : ones.data();
      const uint64_t* yp = j + 1 < ny ? g.row(j + 1, k) : ones.data();
      const uint64_t* zm = k > 0 ? g.row(j, k - 1) : ones.data();
      const uint64_t* zp = k + 1 < nz ? g.row(j, k + 1) : ones.data();
      uint64_t carry = 1;  // left of voxel 0
      for (int w = 0; w < W; ++w) {
        const uint64_t x = o[w] | pad[w];
        const uint64_t next = w + 1 < W ? (o[w + 1] | pad[w + 1]) & 1 : 1;
        const uint64_t left = (x << 1) | carry, right = (x >> 1) | (next << 63);
        carry = x >> 63;
        const uint64_t enclosed = left & right & ym[w] & yp[w] & zm[w] & zp[w];
        occ += __builtin_popcountll(o[w]);
        surf += __builtin_popcountll(o[w] & ~enclosed);
      }
    }
  *occupied = occ;
  *surface = surf;
}

}  // namespace ecs_detail
}  // namespace quadplan
