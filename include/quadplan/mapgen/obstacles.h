// Obstacle maps (paper §III-A): shapes of six types placed at random until each type reaches
// its share of a total occupancy target. Occupancy = share of lattice voxels (point_spacing,
// 0.1 m by default = the box voxels) that are occupied. Ranges are [min, max] pairs sampled
// uniformly; heights (z) are measured above the box floor.
#pragma once

#include <string>
#include <vector>

#include "quadplan/core/result.h"
#include "quadplan/core/rng.h"
#include "quadplan/mapgen/generated_map.h"

namespace quadplan {

// Vertical cylinders standing on the box floor (trees, pillars).
struct GroundCylinderParams {
  double weight = 1.0;                     // [-] relative share of the occupancy (0 = off)
  std::vector<double> radius = {0.2, 0.6};  // [m]
  std::vector<double> height = {1.0, 5.0};  // [m]
  template <class V>
  void visit(V& v) {
    v("weight", weight, "-", "relative share of the total occupancy (0 disables)");
    v("radius", radius, "m", "[min, max] radius");
    v("height", height, "m", "[min, max] height above the floor");
  }
  std::string validate() const;
};

// Cylinders with flat caps, floating at a random height with a random tilted axis (branches,
// bars, pipes).
struct FloatingCylinderParams {
  double weight = 1.0;
  std::vector<double> radius = {0.1, 0.4};       // [m]
  std::vector<double> length = {1.0, 4.0};       // [m]
  std::vector<double> z = {0.5, 4.5};            // [m] centre height above the floor
  std::vector<double> tilt = {0.0, 1.5707963267948966};  // [rad] axis angle from vertical
  template <class V>
  void visit(V& v) {
    v("weight", weight, "-", "relative share of the total occupancy (0 disables)");
    v("radius", radius, "m", "[min, max] radius");
    v("length", length, "m", "[min, max] axis length");
    v("z", z, "m", "[min, max] centre height above the floor");
    v("tilt", tilt, "rad", "[min, max] angle of the axis from vertical (azimuth uniform)");
  }
  std::string validate() const;
};

// Ellipsoids with uniformly random orientation.
struct EllipsoidParams {
  double weight = 1.0;
  std::vector<double> semi_axis = {0.2, 1.2};  // [m] each of the three semi-axes
  std::vector<double> z = {0.5, 4.5};          // [m] centre height above the floor
  template <class V>
  void visit(V& v) {
    v("weight", weight, "-", "relative share of the total occupancy (0 disables)");
    v("semi_axis", semi_axis, "m", "[min, max] of each semi-axis (drawn independently)");
    v("z", z, "m", "[min, max] centre height above the floor");
  }
  std::string validate() const;
};

// Random convex polytopes as H-polytopes around a centre: a randomly rotated regular
// tetrahedron's 4 face normals (which guarantee boundedness) plus extra_faces random normals,
// each face at a random distance from the centre.
struct PolytopeParams {
  double weight = 1.0;
  std::vector<double> offset = {0.4, 1.2};    // [m] face distance from the centre
  std::vector<double> extra_faces = {2, 10};  // [-] number of random faces beyond the 4
  std::vector<double> z = {0.5, 4.5};         // [m] centre height above the floor
  template <class V>
  void visit(V& v) {
    v("weight", weight, "-", "relative share of the total occupancy (0 disables)");
    v("offset", offset, "m", "[min, max] distance of each face plane from the centre");
    v("extra_faces", extra_faces, "-", "[min, max] random faces added to the bounding 4");
    v("z", z, "m", "[min, max] centre height above the floor");
  }
  std::string validate() const;
};

// Rings (circular gates): tori whose axis is horizontal (random yaw) tilted by `tilt`.
struct RingParams {
  double weight = 1.0;
  std::vector<double> radius = {0.6, 1.5};  // [m] major radius (centre of the tube)
  // [m] tube radius; >= 0.087 m (half the 0.1 m voxel diagonal) keeps the rasterised ring
  // closed at the default spacing.
  std::vector<double> tube = {0.1, 0.25};
  std::vector<double> z = {1.0, 4.0};       // [m] centre height above the floor
  std::vector<double> tilt = {0.0, 0.0};    // [rad] rotation of the ring plane away from vertical
  template <class V>
  void visit(V& v) {
    v("weight", weight, "-", "relative share of the total occupancy (0 disables)");
    v("radius", radius, "m", "[min, max] major radius");
    v("tube", tube, "m", "[min, max] tube (minor) radius");
    v("z", z, "m", "[min, max] centre height above the floor");
    v("tilt", tilt, "rad", "[min, max] tilt of the ring plane from vertical");
  }
  std::string validate() const;
};

// Rectangular gates: a frame of bars (thickness `bar`, depth along the normal `depth`).
struct GateParams {
  double weight = 1.0;
  std::vector<double> width = {1.2, 3.0};   // [m] outer width
  std::vector<double> height = {1.2, 3.0};  // [m] outer height
  std::vector<double> bar = {0.1, 0.3};     // [m] frame bar thickness (in the gate plane)
  std::vector<double> depth = {0.1, 0.3};   // [m] frame depth along the gate normal
  std::vector<double> z = {1.0, 4.0};       // [m] centre height above the floor
  std::vector<double> tilt = {0.0, 0.0};    // [rad] tilt of the gate plane from vertical
  template <class V>
  void visit(V& v) {
    v("weight", weight, "-", "relative share of the total occupancy (0 disables)");
    v("width", width, "m", "[min, max] outer width");
    v("height", height, "m", "[min, max] outer height");
    v("bar", bar, "m", "[min, max] bar thickness");
    v("depth", depth, "m", "[min, max] depth along the gate normal");
    v("z", z, "m", "[min, max] centre height above the floor");
    v("tilt", tilt, "rad", "[min, max] tilt of the gate plane from vertical");
  }
  std::string validate() const;
};

struct ObstacleParams {
  // [-] total occupancy target, drawn uniformly in [min, max] per map (paper: [0, 0.25]).
  std::vector<double> total_occupancy = {0.0, 0.25};
  // true: type shares are weight_k * U(0, 1), normalised (a random split, as the authors did);
  // false: shares are the normalised weights.
  bool random_split = true;
  // [-] a type stops after this many consecutive rejected shapes (a shape is rejected when it
  // would push the occupancy above the target).
  int max_rejections = 20;
  int max_shapes = 5000;  // [-] bound on shapes sampled per map (all types together)
  GroundCylinderParams ground_cylinders;
  FloatingCylinderParams floating_cylinders;
  EllipsoidParams ellipsoids;
  PolytopeParams polytopes;
  RingParams rings;
  GateParams gates;

  template <class V>
  void visit(V& v) {
    v("total_occupancy", total_occupancy, "-", "[min, max] of the total occupancy target");
    v("random_split", random_split, "", "split the total over types with random shares");
    v("max_rejections", max_rejections, "-", "consecutive rejected shapes that end a type");
    v("max_shapes", max_shapes, "-", "bound on shapes sampled per map");
    v("ground_cylinders", ground_cylinders, "", "vertical cylinders on the floor");
    v("floating_cylinders", floating_cylinders, "", "tilted floating cylinders");
    v("ellipsoids", ellipsoids, "", "randomly oriented ellipsoids");
    v("polytopes", polytopes, "", "random convex H-polytopes");
    v("rings", rings, "", "tori (circular gates)");
    v("gates", gates, "", "rectangular gate frames");
  }
  std::string validate() const;
};

// Obstacle type names in placement order (also the info key suffixes).
const std::vector<std::string>& obstacleTypeNames();

// Obstacle map without start/goal. info: occupancy_target, occupancy (achieved),
// target_<type>, occupancy_<type>, shapes_<type>, shapes_rejected.
Result<GeneratedMap> generateObstacles(const ObstacleParams& params, const GridSpec& box,
                                       double spacing, Rng& rng);

}  // namespace quadplan
