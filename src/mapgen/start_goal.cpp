#include "quadplan/mapgen/start_goal.h"

#include <cmath>
#include <sstream>

#include "quadplan/mapgen/raster.h"

namespace quadplan {

std::string StartGoalParams::validate() const {
  std::string e = checkRange("start_goal.z", z, -INFINITY, INFINITY);
  if (!e.empty()) return e;
  std::ostringstream os;
  if (!std::isfinite(xy_margin) || xy_margin < 0.0)
    os << "start_goal.xy_margin must be >= 0 (got " << xy_margin << ")";
  else if (!std::isfinite(min_separation_ratio) || min_separation_ratio < 0.0)
    os << "start_goal.min_separation_ratio must be >= 0 (got " << min_separation_ratio << ")";
  else if (!std::isfinite(min_clearance) || min_clearance < 0.0)
    os << "start_goal.min_clearance must be >= 0 (got " << min_clearance << ")";
  else if (max_samples < 1)
    os << "start_goal.max_samples must be >= 1 (got " << max_samples << ")";
  return os.str();
}

Result<std::pair<Vec3, Vec3>> sampleStartGoal(const StartGoalParams& params, const VoxelGrid& raw,
                                              const std::vector<float>& raw_distance,
                                              const VoxelGrid& inflated, Rng& rng) {
  using R = Result<std::pair<Vec3, Vec3>>;
  const std::string err = params.validate();
  if (!err.empty()) return R::failure(Status::kInvalidInput, err);
  if (static_cast<int64_t>(raw_distance.size()) != raw.numVoxels() ||
      inflated.dims() != raw.dims())
    return R::failure(Status::kInvalidInput,
                      "start/goal sampling: distance field and inflated grid must match the grid");
  const Vec3& o = raw.origin();
  const Vec3 size = raw.spec().size;
  const double res = raw.resolution();
  IndexRange r[3];
  for (int a = 0; a < 2; ++a)
    r[a] = centreRange(o(a) + params.xy_margin, o(a) + size(a) - params.xy_margin, o(a), res,
                       raw.dims()(a));
  r[2] = centreRange(o.z() + params.z[0], o.z() + params.z[1], o.z(), res, raw.dims().z());
  for (const IndexRange& ri : r)
    if (ri.first > ri.last)
      return R::failure(Status::kInvalidInput,
                        "start/goal region is empty (xy_margin / z range outside the box)");

  auto draw = [&]() {
    return Vec3i(static_cast<int>(rng.integer(r[0].first, r[0].last)),
                 static_cast<int>(rng.integer(r[1].first, r[1].last)),
                 static_cast<int>(rng.integer(r[2].first, r[2].last)));
  };
  // float distances: accept exact lattice distances despite rounding (0.6 m vs 6 * 0.1f).
  const double clearance = params.min_clearance * (1.0 - 1e-6);
  auto valid = [&](const Vec3i& c) {
    const int64_t idx = raw.linear(c);
    return raw_distance[idx] >= clearance && !inflated.occupiedLinear(idx);
  };
  const double min_sep = params.min_separation_ratio * size.x();
  constexpr int kGoalsPerStart = 64;  // then a new start (the first may sit in a corner)
  int samples = 0;
  while (samples < params.max_samples) {
    const Vec3i s = draw();
    ++samples;
    if (!valid(s)) continue;
    const Vec3 sp = raw.center(s);
    for (int k = 0; k < kGoalsPerStart && samples < params.max_samples; ++k) {
      const Vec3i g = draw();
      ++samples;
      if (!valid(g)) continue;
      const Vec3 gp = raw.center(g);
      if ((gp - sp).norm() >= min_sep) return R::success({sp, gp});
    }
  }
  std::ostringstream os;
  os << "no start/goal pair with clearance >= " << params.min_clearance << " m and separation >= "
     << min_sep << " m in " << params.max_samples << " samples";
  return R::failure(Status::kNoSolution, os.str());
}

}  // namespace quadplan
