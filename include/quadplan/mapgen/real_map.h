// Real maps (paper §III-A): fixed-size windows (the box size) cropped from a large point cloud,
// with the local ground level at the bottom, shifted to the box origin.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "quadplan/core/result.h"
#include "quadplan/core/rng.h"
#include "quadplan/mapgen/generated_map.h"

namespace quadplan {

// Reads a cloud file (e.g. quadplan::loadCloud of map/cloud_io.h).
using CloudLoader = std::function<Result<std::vector<Vec3>>(const std::string& path)>;

struct RealMapParams {
  std::string cloud;  // path of the cloud file (read through a CloudLoader); "" = preloaded
  // true: the window's x/y lower corner is drawn uniformly inside the cloud's x/y extent (the
  // window is centred on an axis where the cloud is narrower than the window);
  // false: window_xy is used.
  bool sample_window = true;
  std::vector<double> window_xy = {0.0, 0.0};  // [m] window lower x, y corner in cloud frame
  // [-] ground level = this quantile of the z of the points in the window's x/y footprint (low
  // but above isolated outliers below the ground).
  double ground_percentile = 0.02;
  double ground_offset = 0.0;  // [m] window bottom = ground level - ground_offset
  // Windows with fewer points or a smaller occupied share of the lattice voxels are rejected.
  int min_points = 500;                 // [-]
  double min_occupied_fraction = 0.002;  // [-] occupied lattice voxels / all lattice voxels
  int max_window_attempts = 50;         // [-] window samples before kNoSolution
  bool downsample = true;  // true: one point (voxel centre) per lattice voxel; false: raw points

  template <class V>
  void visit(V& v) {
    v("cloud", cloud, "", "cloud file to crop (read by the caller's loader)");
    v("sample_window", sample_window, "", "draw the window position from the seed");
    v("window_xy", window_xy, "m", "window lower x, y corner (cloud frame) if not sampled");
    v("ground_percentile", ground_percentile, "-", "quantile of z taken as the ground level");
    v("ground_offset", ground_offset, "m", "window bottom below the ground level");
    v("min_points", min_points, "-", "reject windows with fewer points");
    v("min_occupied_fraction", min_occupied_fraction, "-",
      "reject windows with a smaller occupied voxel share");
    v("max_window_attempts", max_window_attempts, "-", "window samples before giving up");
    v("downsample", downsample, "", "one point per voxel (voxel centres)");
  }
  std::string validate() const;
};

// Crops a box-sized window out of `cloud` (non-finite points ignored) and shifts it so the
// window's lower corner lands on box.origin. info: window_x, window_y, window_z (cloud-frame
// lower corner), ground_z, window_attempts, window_points, occupied_fraction, cloud_points.
// kInvalidInput for an empty cloud, kNoSolution when every window was nearly empty.
Result<GeneratedMap> cropRealMap(const std::vector<Vec3>& cloud, const RealMapParams& params,
                                 const GridSpec& box, double spacing, Rng& rng);

}  // namespace quadplan
