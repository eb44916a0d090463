#include "quadplan/ecs/ecs.h"

#include "quadplan/ecs/ecs_bits.h"

#include <algorithm>
#include <cmath>
#include <limits>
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

namespace {
// The indices from the bit grid g of the box `spec` (whole voxels).
Ecs ecsOf(const ecs_detail::BitGrid& g, const GridSpec& spec, double robot_radius) {
  Ecs e;
  e.voxels = static_cast<int64_t>(g.dims.x()) * g.dims.y() * g.dims.z();
  int64_t surface = 0;
  ecs_detail::countSurface(g, &e.occupied, &surface);
  const double h = spec.resolution;
  const Vec3& s = spec.size;
  e.density = static_cast<double>(e.occupied) * h * h * h / (s.x() * s.y() * s.z());
  e.structure = e.occupied > 0 ? static_cast<double>(surface) / e.occupied : 0.0;
  if (e.occupied == 0) {
    e.clutter = 0.0;
    e.max_free_distance = std::numeric_limits<double>::infinity();
  } else if (e.occupied == e.voxels) {
    e.clutter = std::numeric_limits<double>::infinity();
    e.max_free_distance = 0.0;
  } else {
    e.max_free_distance =
        std::sqrt(static_cast<double>(ecs_detail::maxFreeSquared(g))) * spec.resolution;
    e.clutter = robot_radius / e.max_free_distance;
  }
  return e;
}
}  // namespace

Ecs computeEcs(const VoxelGrid& grid, double robot_radius) {
  // Kept per thread: the pipeline computes one ECS per map.
  thread_local ecs_detail::BitGrid bits;
  ecs_detail::fromVoxelGrid(grid, &bits);
  return ecsOf(bits, grid.spec(), robot_radius);
}

Result<Ecs> computeEcs(const std::vector<Vec3>& points, const EcsParams& params,
                       InsertStats* stats) {
  const std::string err = params.validate();
  if (!err.empty()) return Result<Ecs>::failure(Status::kInvalidInput, err);
  // Straight into bits: no byte grid (1 MB to clear and page in per call) is needed.
  thread_local ecs_detail::BitGrid bits;
  InsertStats st;
  ecs_detail::voxelise(points, params.grid, &bits, &st);
  if (stats) *stats = st;
  Result<Ecs> r = Result<Ecs>::success(ecsOf(bits, params.grid.wholeVoxels(), params.robot_radius));
  r.stats["points_inserted"] = static_cast<double>(st.inserted);
  r.stats["points_outside"] = static_cast<double>(st.outside);
  r.stats["points_non_finite"] = static_cast<double>(st.non_finite);
  return r;
}

}  // namespace quadplan
