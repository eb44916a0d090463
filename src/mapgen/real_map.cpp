#include "quadplan/mapgen/real_map.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "quadplan/mapgen/raster.h"

namespace quadplan {

std::string RealMapParams::validate() const {
  std::ostringstream os;
  if (window_xy.size() != 2 || !std::isfinite(window_xy[0]) || !std::isfinite(window_xy[1]))
    os << "real.window_xy must be 2 finite numbers";
  else if (!(ground_percentile >= 0.0 && ground_percentile <= 1.0))
    os << "real.ground_percentile must be in [0, 1] (got " << ground_percentile << ")";
  else if (!std::isfinite(ground_offset))
    os << "real.ground_offset must be finite";
  else if (min_points < 0)
    os << "real.min_points must be >= 0 (got " << min_points << ")";
  else if (!(min_occupied_fraction >= 0.0 && min_occupied_fraction <= 1.0))
    os << "real.min_occupied_fraction must be in [0, 1] (got " << min_occupied_fraction << ")";
  else if (max_window_attempts < 1)
    os << "real.max_window_attempts must be >= 1 (got " << max_window_attempts << ")";
  return os.str();
}

Result<GeneratedMap> cropRealMap(const std::vector<Vec3>& cloud, const RealMapParams& params,
                                 const GridSpec& box, double spacing, Rng& rng) {
  using R = Result<GeneratedMap>;
  const std::string err = params.validate();
  if (!err.empty()) return R::failure(Status::kInvalidInput, err);
  auto lattice = makeLatticeGrid(box, spacing);
  if (!lattice.ok()) return R::failureFrom(lattice);
  const VoxelGrid empty = lattice.value;

  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  int64_t finite = 0;
  for (const Vec3& p : cloud) {
    if (!p.allFinite()) continue;
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
    ++finite;
  }
  if (finite == 0) return R::failure(Status::kInvalidInput, "real map: cloud has no finite points");

  const Vec3& size = box.size;
  std::vector<double> zs;
  std::vector<Vec3> kept;
  for (int attempt = 1; attempt <= params.max_window_attempts; ++attempt) {
    double w[2];
    for (int a = 0; a < 2; ++a) {
      const double extent = hi(a) - lo(a);
      const double u = rng.uniform01();  // drawn on every axis: stream independent of extent
      if (!params.sample_window)
        w[a] = params.window_xy[a];
      else if (extent > size(a))
        w[a] = lo(a) + u * (extent - size(a));
      else
        w[a] = lo(a) + 0.5 * (extent - size(a));  // cloud narrower than the window: centre it
    }
    auto inFootprint = [&](const Vec3& p) {
      return p.allFinite() && p.x() >= w[0] && p.x() < w[0] + size.x() && p.y() >= w[1] &&
             p.y() < w[1] + size.y();
    };
    zs.clear();
    for (const Vec3& p : cloud)
      if (inFootprint(p)) zs.push_back(p.z());
    const bool last = attempt == params.max_window_attempts || !params.sample_window;
    if (zs.empty() || static_cast<int64_t>(zs.size()) < params.min_points) {
      if (last) break;
      continue;
    }
    // Robust ground: a low quantile ignores isolated points below the terrain.
    const size_t q = static_cast<size_t>(
        std::floor(params.ground_percentile * static_cast<double>(zs.size() - 1)));
    std::nth_element(zs.begin(), zs.begin() + q, zs.end());
    const double ground = zs[q];
    const double z0 = ground - params.ground_offset;
    const Vec3 corner(w[0], w[1], z0);
    const Vec3 shift = box.origin - corner;

    VoxelGrid grid = empty;
    kept.clear();
    int64_t in_window = 0;
    for (const Vec3& p : cloud) {
      if (!inFootprint(p) || p.z() < z0 || p.z() >= z0 + size.z()) continue;
      const Vec3 s = p + shift;
      const Vec3i ijk = grid.toIndex(s);
      if (!grid.inBounds(ijk)) continue;  // rounding at the upper faces
      grid.setOccupied(ijk);
      ++in_window;
      if (!params.downsample) kept.push_back(s);
    }
    const double occupied = static_cast<double>(grid.countOccupied()) / grid.numVoxels();
    if (in_window < params.min_points || occupied < params.min_occupied_fraction ||
        in_window == 0) {
      if (last) break;
      continue;
    }
    GeneratedMap out;
    out.type = "real";
    out.box = box;
    out.points = params.downsample ? grid.occupiedCenters() : std::move(kept);
    out.info["window_x"] = w[0];
    out.info["window_y"] = w[1];
    out.info["window_z"] = z0;
    out.info["ground_z"] = ground;
    out.info["window_attempts"] = attempt;
    out.info["window_points"] = static_cast<double>(in_window);
    out.info["occupied_fraction"] = occupied;
    out.info["cloud_points"] = static_cast<double>(cloud.size());
    return R::success(std::move(out));
  }
  std::ostringstream os;
  os << "real map: no window with >= " << params.min_points << " points and occupied share >= "
     << params.min_occupied_fraction << " in "
     << (params.sample_window ? params.max_window_attempts : 1) << " attempt(s)";
  return R::failure(Status::kNoSolution, os.str());
}

}  // namespace quadplan
