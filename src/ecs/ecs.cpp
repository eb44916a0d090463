#include "quadplan/ecs/ecs.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace quadplan {

std::string EcsParams::validate() const {
  const std::string g = grid.validate();
  if (!g.empty()) return g;
  if (!std::isfinite(robot_radius) || robot_radius <= 0.0) {
    std::ostringstream os;
    os << "robot radius must be positive (got " << robot_radius << ")";
    return os.str();
  }
  return "";
}

Ecs computeEcs(const VoxelGrid& grid, double robot_radius) {
  Ecs e;
  e.voxels = grid.numVoxels();
  const Vec3i& d = grid.dims();
  const auto& occ = grid.data();
  const int64_t nx = d.x(), ny = d.y(), nz = d.z(), plane = nx * ny;

  // Structure: count occupied voxels and those with an in-box free face neighbour. Row by row
  // with branch-free byte arithmetic (vectorised): out-of-box neighbours read a row of ones
  // (never free), so the border needs no test per voxel.
  int64_t surface = 0;
  const std::vector<uint8_t> ones(static_cast<size_t>(nx), 1);
  std::vector<uint8_t> nb(static_cast<size_t>(nx));  // 1 where a y/z neighbour is free
  for (int64_t k = 0; k < nz; ++k)
    for (int64_t j = 0; j < ny; ++j) {
      const int64_t row = k * plane + j * nx;
      const uint8_t* o = &occ[row];
      const uint8_t* ym = j > 0 ? o - nx : ones.data();
      const uint8_t* yp = j + 1 < ny ? o + nx : ones.data();
      const uint8_t* zm = k > 0 ? o - plane : ones.data();
      const uint8_t* zp = k + 1 < nz ? o + plane : ones.data();
      // occupancy bytes are 0 or 1 (VoxelGrid's invariant)
      uint32_t occupied = 0, surf = 0;
      for (int64_t i = 0; i < nx; ++i) {
        nb[i] = static_cast<uint8_t>((ym[i] & yp[i] & zm[i] & zp[i]) ^ 1);
        occupied += o[i];
      }
      // x neighbours: i - 1 and i + 1 inside the row.
      if (nx == 1) {
        surf += o[0] & nb[0];
      } else {
        surf += o[0] & (nb[0] | (o[1] ^ 1));
        for (int64_t i = 1; i + 1 < nx; ++i)
          surf += o[i] & (nb[i] | ((o[i - 1] & o[i + 1]) ^ 1));
        surf += o[nx - 1] & (nb[nx - 1] | (o[nx - 2] ^ 1));
      }
      e.occupied += occupied;
      surface += surf;
    }
  const double h = grid.resolution();
  const Vec3& s = grid.spec().size;
  e.density = static_cast<double>(e.occupied) * h * h * h / (s.x() * s.y() * s.z());
  e.structure = e.occupied > 0 ? static_cast<double>(surface) / e.occupied : 0.0;

  if (e.occupied == 0) {
    e.clutter = 0.0;
    e.max_free_distance = std::numeric_limits<double>::infinity();
  } else if (e.occupied == e.voxels) {
    e.clutter = std::numeric_limits<double>::infinity();
    e.max_free_distance = 0.0;
  } else {
    e.max_free_distance = maxFreeDistance(grid);
    e.clutter = robot_radius / e.max_free_distance;
  }
  return e;
}

Result<Ecs> computeEcs(const std::vector<Vec3>& points, const EcsParams& params,
                       InsertStats* stats) {
  const std::string err = params.validate();
  if (!err.empty()) return Result<Ecs>::failure(Status::kInvalidInput, err);
  auto grid = VoxelGrid::create(params.grid);
  if (!grid.ok()) return Result<Ecs>::failureFrom(grid);
  const InsertStats st = grid.value.insertPoints(points);
  if (stats) *stats = st;
  Result<Ecs> r =
      Result<Ecs>::success(computeEcs(grid.value, params.robot_radius));
  r.stats["points_inserted"] = static_cast<double>(st.inserted);
  r.stats["points_outside"] = static_cast<double>(st.outside);
  r.stats["points_non_finite"] = static_cast<double>(st.non_finite);
  return r;
}

}  // namespace quadplan
