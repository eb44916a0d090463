#include "quadplan/mapgen/obstacles.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "quadplan/mapgen/raster.h"

namespace quadplan {

namespace {
constexpr double kHalfPi = 1.5707963267948966;
constexpr double kTwoPi = 6.283185307179586;

std::string firstError(const std::string& a, const std::string& b) {
  return a.empty() ? b : a;
}
std::string weightError(const char* type, double w) {
  if (std::isfinite(w) && w >= 0.0) return "";
  std::ostringstream os;
  os << type << ".weight must be >= 0 (got " << w << ")";
  return os.str();
}

// Uniform direction on the unit sphere.
Vec3 randomUnit(Rng& rng) {
  const double z = rng.uniform(-1.0, 1.0);
  const double phi = rng.uniform(0.0, kTwoPi);
  const double s = std::sqrt(std::max(0.0, 1.0 - z * z));
  return Vec3(s * std::cos(phi), s * std::sin(phi), z);
}

// Uniform rotation (Shoemake's method: a uniform unit quaternion from three uniforms).
Eigen::Matrix3d randomRotation(Rng& rng) {
  const double u1 = rng.uniform01(), u2 = rng.uniform(0.0, kTwoPi), u3 = rng.uniform(0.0, kTwoPi);
  const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
  return Eigen::Quaterniond(b * std::cos(u3), a * std::sin(u2), a * std::cos(u2), b * std::sin(u3))
      .normalized()
      .toRotationMatrix();
}

// Orthonormal frame of a planar shape (ring, gate): n = plane normal (horizontal at tilt 0,
// azimuth yaw), u = horizontal in-plane axis, v = in-plane axis that is vertical at tilt 0.
struct PlaneFrame {
  Vec3 n, u, v;
};
PlaneFrame planeFrame(double yaw, double tilt) {
  const double cy = std::cos(yaw), sy = std::sin(yaw), ct = std::cos(tilt), st = std::sin(tilt);
  return {Vec3(ct * cy, ct * sy, st), Vec3(-sy, cy, 0.0), Vec3(-st * cy, -st * sy, ct)};
}

// Position with x, y uniform over the box and z = floor + height.
Vec3 randomCentre(const GridSpec& box, double height, Rng& rng) {
  const double x = rng.uniform(box.origin.x(), box.origin.x() + box.size.x());
  const double y = rng.uniform(box.origin.y(), box.origin.y() + box.size.y());
  return Vec3(x, y, box.origin.z() + height);
}

enum ObstacleType { kGroundCyl = 0, kFloatCyl, kEllipsoid, kPolytope, kRing, kGate, kNumTypes };

// Samples one shape of `type` and appends the free voxels it would occupy (up to `limit`).
void sampleShape(int type, const ObstacleParams& P, const GridSpec& box, Rng& rng,
                 const VoxelGrid& grid, size_t limit, std::vector<Vec3i>* out) {
  switch (type) {
    case kGroundCyl: {
      const auto& q = P.ground_cylinders;
      const double r = sampleRange(q.radius, rng), h = sampleRange(q.height, rng);
      const Vec3 c = randomCentre(box, 0.0, rng);
      const double r2 = r * r;
      collectFreeInside(
          grid, c - Vec3(r, r, 0.0), c + Vec3(r, r, h),
          [&](const Vec3& p) { return (p.head<2>() - c.head<2>()).squaredNorm() <= r2; }, out,
          limit);
      break;
    }
    case kFloatCyl: {
      const auto& q = P.floating_cylinders;
      const double r = sampleRange(q.radius, rng), len = sampleRange(q.length, rng);
      const Vec3 c = randomCentre(box, sampleRange(q.z, rng), rng);
      const double tilt = sampleRange(q.tilt, rng), az = rng.uniform(0.0, kTwoPi);
      const Vec3 a(std::sin(tilt) * std::cos(az), std::sin(tilt) * std::sin(az), std::cos(tilt));
      Vec3 half;
      for (int k = 0; k < 3; ++k)
        half(k) = 0.5 * len * std::abs(a(k)) + r * std::sqrt(std::max(0.0, 1.0 - a(k) * a(k)));
      const double r2 = r * r, hl = 0.5 * len;
      collectFreeInside(
          grid, c - half, c + half,
          [&](const Vec3& p) {
            const Vec3 d = p - c;
            const double t = d.dot(a);
            return std::abs(t) <= hl && (d - t * a).squaredNorm() <= r2;
          },
          out, limit);
      break;
    }
    case kEllipsoid: {
      const auto& q = P.ellipsoids;
      const Vec3 axes(sampleRange(q.semi_axis, rng), sampleRange(q.semi_axis, rng),
                      sampleRange(q.semi_axis, rng));
      const Vec3 c = randomCentre(box, sampleRange(q.z, rng), rng);
      const Eigen::Matrix3d R = randomRotation(rng);
      // Half extent along world axis k: sqrt(sum_j (R_kj a_j)^2).
      const Vec3 half = (R * axes.asDiagonal()).rowwise().norm();
      // Quadratic form M = R diag(1/a^2) R^T: inside iff d^T M d <= 1.
      const Eigen::Matrix3d M = R * axes.cwiseInverse().cwiseAbs2().asDiagonal() * R.transpose();
      collectFreeInside(
          grid, c - half, c + half,
          [&](const Vec3& p) {
            const Vec3 d = p - c;
            return d.dot(M * d) <= 1.0;
          },
          out, limit);
      break;
    }
    case kPolytope: {
      const auto& q = P.polytopes;
      const Vec3 c = randomCentre(box, sampleRange(q.z, rng), rng);
      const Eigen::Matrix3d R = randomRotation(rng);
      // Face normals of a regular tetrahedron bound the polytope for any positive offsets.
      const double k = 1.0 / std::sqrt(3.0);
      const std::array<Vec3, 4> tet = {Vec3(k, k, k), Vec3(k, -k, -k), Vec3(-k, k, -k),
                                       Vec3(-k, -k, k)};
      Polytope poly;
      for (int f = 0; f < 4; ++f) {
        const Vec3 n = R * tet[f];
        poly.addHalfspace(n, n.dot(c) + sampleRange(q.offset, rng));
      }
      const int extra = static_cast<int>(rng.integer(static_cast<int64_t>(q.extra_faces[0]),
                                                     static_cast<int64_t>(q.extra_faces[1])));
      for (int f = 0; f < extra; ++f) {
        const Vec3 n = randomUnit(rng);
        poly.addHalfspace(n, n.dot(c) + sampleRange(q.offset, rng));
      }
      // Exact bounding box from the vertices: solutions of three face equations that satisfy
      // all faces (at most C(14, 3) = 364 small solves; far cheaper than scanning the
      // tetrahedron's box, which can be ~30x the polytope's volume).
      const int faces = poly.numFaces();
      Vec3 lo = Vec3::Constant(INFINITY), hi = Vec3::Constant(-INFINITY);
      for (int f0 = 0; f0 < faces; ++f0)
        for (int f1 = f0 + 1; f1 < faces; ++f1)
          for (int f2 = f1 + 1; f2 < faces; ++f2) {
            Eigen::Matrix3d N;
            N << poly.A.row(f0), poly.A.row(f1), poly.A.row(f2);
            const Eigen::FullPivLU<Eigen::Matrix3d> lu(N);
            if (!lu.isInvertible()) continue;
            const Vec3 v = lu.solve(Vec3(poly.b(f0), poly.b(f1), poly.b(f2)));
            if (poly.violation(v) > 1e-9) continue;
            lo = lo.cwiseMin(v);
            hi = hi.cwiseMax(v);
          }
      collectFreeInside(
          grid, lo, hi,
          [&](const Vec3& p) {
            for (int f = 0; f < faces; ++f)
              if (poly.A(f, 0) * p.x() + poly.A(f, 1) * p.y() + poly.A(f, 2) * p.z() > poly.b(f))
                return false;
            return true;
          },
          out, limit);
      break;
    }
    case kRing: {
      const auto& q = P.rings;
      const double R = sampleRange(q.radius, rng), r = sampleRange(q.tube, rng);
      const Vec3 c = randomCentre(box, sampleRange(q.z, rng), rng);
      const double yaw = rng.uniform(0.0, kTwoPi), tilt = sampleRange(q.tilt, rng);
      const Vec3 n = planeFrame(yaw, tilt).n;
      Vec3 half;
      for (int k = 0; k < 3; ++k) half(k) = R * std::sqrt(std::max(0.0, 1.0 - n(k) * n(k))) + r;
      const double r2 = r * r;
      collectFreeInside(
          grid, c - half, c + half,
          [&](const Vec3& p) {
            const Vec3 d = p - c;
            const double h = d.dot(n);
            const double rho = (d - h * n).norm() - R;
            return rho * rho + h * h <= r2;
          },
          out, limit);
      break;
    }
    case kGate: {
      const auto& q = P.gates;
      const double w = sampleRange(q.width, rng), h = sampleRange(q.height, rng);
      const double bar = sampleRange(q.bar, rng), depth = sampleRange(q.depth, rng);
      const Vec3 c = randomCentre(box, sampleRange(q.z, rng), rng);
      const double yaw = rng.uniform(0.0, kTwoPi), tilt = sampleRange(q.tilt, rng);
      const PlaneFrame F = planeFrame(yaw, tilt);
      const double hw = 0.5 * w, hh = 0.5 * h, hd = 0.5 * depth;
      const Vec3 half = F.u.cwiseAbs() * hw + F.v.cwiseAbs() * hh + F.n.cwiseAbs() * hd;
      collectFreeInside(
          grid, c - half, c + half,
          [&](const Vec3& p) {
            const Vec3 d = p - c;
            const double a = std::abs(d.dot(F.u)), b = std::abs(d.dot(F.v));
            if (std::abs(d.dot(F.n)) > hd || a > hw || b > hh) return false;
            return a >= hw - bar || b >= hh - bar;  // on the frame, not in the opening
          },
          out, limit);
      break;
    }
    default:
      break;
  }
}
}  // namespace

const std::vector<std::string>& obstacleTypeNames() {
  static const std::vector<std::string> names = {"ground_cylinders", "floating_cylinders",
                                                 "ellipsoids",       "polytopes",
                                                 "rings",            "gates"};
  return names;
}

std::string GroundCylinderParams::validate() const {
  return firstError(firstError(weightError("ground_cylinders", weight),
                   checkRange("ground_cylinders.radius", radius, 1e-6, INFINITY)),
              checkRange("ground_cylinders.height", height, 1e-6, INFINITY));
}

std::string FloatingCylinderParams::validate() const {
  std::string e = weightError("floating_cylinders", weight);
  e = firstError(e, checkRange("floating_cylinders.radius", radius, 1e-6, INFINITY));
  e = firstError(e, checkRange("floating_cylinders.length", length, 1e-6, INFINITY));
  e = firstError(e, checkRange("floating_cylinders.z", z, -INFINITY, INFINITY));
  return firstError(e, checkRange("floating_cylinders.tilt", tilt, 0.0, kHalfPi + 1e-9));
}

std::string EllipsoidParams::validate() const {
  std::string e = weightError("ellipsoids", weight);
  e = firstError(e, checkRange("ellipsoids.semi_axis", semi_axis, 1e-6, INFINITY));
  return firstError(e, checkRange("ellipsoids.z", z, -INFINITY, INFINITY));
}

std::string PolytopeParams::validate() const {
  std::string e = weightError("polytopes", weight);
  e = firstError(e, checkRange("polytopes.offset", offset, 1e-6, INFINITY));
  e = firstError(e, checkRange("polytopes.extra_faces", extra_faces, 0.0, 1000.0));
  if (e.empty() && (extra_faces[0] != std::floor(extra_faces[0]) ||
                    extra_faces[1] != std::floor(extra_faces[1])))
    e = "polytopes.extra_faces must be whole numbers";
  return firstError(e, checkRange("polytopes.z", z, -INFINITY, INFINITY));
}

std::string RingParams::validate() const {
  std::string e = weightError("rings", weight);
  e = firstError(e, checkRange("rings.radius", radius, 1e-6, INFINITY));
  e = firstError(e, checkRange("rings.tube", tube, 1e-6, INFINITY));
  e = firstError(e, checkRange("rings.z", z, -INFINITY, INFINITY));
  e = firstError(e, checkRange("rings.tilt", tilt, -kHalfPi - 1e-9, kHalfPi + 1e-9));
  if (e.empty() && tube[1] >= radius[0])
    e = "rings.tube max must be smaller than rings.radius min (the ring needs a hole)";
  return e;
}

std::string GateParams::validate() const {
  std::string e = weightError("gates", weight);
  e = firstError(e, checkRange("gates.width", width, 1e-6, INFINITY));
  e = firstError(e, checkRange("gates.height", height, 1e-6, INFINITY));
  e = firstError(e, checkRange("gates.bar", bar, 1e-6, INFINITY));
  e = firstError(e, checkRange("gates.depth", depth, 1e-6, INFINITY));
  e = firstError(e, checkRange("gates.z", z, -INFINITY, INFINITY));
  e = firstError(e, checkRange("gates.tilt", tilt, -kHalfPi - 1e-9, kHalfPi + 1e-9));
  if (e.empty() && (width[0] <= 2.0 * bar[1] || height[0] <= 2.0 * bar[1]))
    e = "gates.width and gates.height min must exceed twice gates.bar max (the gate needs an "
        "opening)";
  return e;
}

std::string ObstacleParams::validate() const {
  std::string e = checkRange("obstacles.total_occupancy", total_occupancy, 0.0, 1.0);
  if (e.empty() && max_rejections < 1) e = "obstacles.max_rejections must be >= 1";
  if (e.empty() && max_shapes < 0) e = "obstacles.max_shapes must be >= 0";
  for (const std::string& sub :
       {ground_cylinders.validate(), floating_cylinders.validate(), ellipsoids.validate(),
        polytopes.validate(), rings.validate(), gates.validate()})
    if (e.empty() && !sub.empty()) e = "obstacles." + sub;
  if (e.empty() && total_occupancy[1] > 0.0 &&
      ground_cylinders.weight + floating_cylinders.weight + ellipsoids.weight +
              polytopes.weight + rings.weight + gates.weight <=
          0.0)
    e = "obstacles: all type weights are 0 but the occupancy target can be positive";
  return e;
}

Result<GeneratedMap> generateObstacles(const ObstacleParams& params, const GridSpec& box,
                                       double spacing, Rng& rng) {
  const std::string err = params.validate();
  if (!err.empty()) return Result<GeneratedMap>::failure(Status::kInvalidInput, err);
  auto lattice = makeLatticeGrid(box, spacing);
  if (!lattice.ok()) return Result<GeneratedMap>::failureFrom(lattice);
  VoxelGrid& grid = lattice.value;
  const double voxels = static_cast<double>(grid.numVoxels());

  const double weights[kNumTypes] = {params.ground_cylinders.weight,
                                     params.floating_cylinders.weight,
                                     params.ellipsoids.weight,
                                     params.polytopes.weight,
                                     params.rings.weight,
                                     params.gates.weight};
  const double total = sampleRange(params.total_occupancy, rng);
  double share[kNumTypes], share_sum = 0.0;
  for (int t = 0; t < kNumTypes; ++t) {
    const double u = rng.uniform01();  // drawn even when unused: stream independent of flags
    share[t] = weights[t] * (params.random_split ? u : 1.0);
    share_sum += share[t];
  }
  // Targets in voxels; the last active type absorbs the per-type rounding so the targets sum
  // to the rounded total.
  const int64_t total_target = std::llround(total * voxels);
  int64_t target[kNumTypes], occ[kNumTypes] = {0}, shapes[kNumTypes] = {0};
  int64_t assigned = 0;
  int last_active = -1;
  for (int t = 0; t < kNumTypes; ++t) {
    target[t] = share_sum > 0.0 ? std::llround(total * voxels * share[t] / share_sum) : 0;
    assigned += target[t];
    if (weights[t] > 0.0) last_active = t;
  }
  if (last_active >= 0) target[last_active] = std::max<int64_t>(0, target[last_active] +
                                                                       total_target - assigned);

  // Round-robin placement. A shape adding n new voxels against a remaining deficit D is kept
  // iff 0 < n <= D: the occupancy never exceeds a target (it cannot be taken back), and a type
  // ends at its target or after max_rejections consecutive rejections. A top-up phase then
  // applies the same rule to the total, so small shapes of any type fill what the large
  // shapes of other types left; the final undershoot is below the smallest shapes tried.
  std::vector<Vec3i> buf;
  int rejections[kNumTypes] = {0};
  bool done[kNumTypes];
  for (int t = 0; t < kNumTypes; ++t) done[t] = weights[t] <= 0.0 || target[t] <= 0;
  int sampled = 0, rejected = 0;
  auto tryShape = [&](int t, int64_t deficit) {
    buf.clear();
    // Counting stops at deficit + 1 voxels: such a shape is rejected anyway.
    sampleShape(t, params, box, rng, grid, static_cast<size_t>(deficit + 1), &buf);
    ++sampled;
    const int64_t n = static_cast<int64_t>(buf.size());
    if (n <= 0 || n > deficit) {
      ++rejected;
      return false;
    }
    for (const Vec3i& c : buf) grid.setOccupied(c);
    occ[t] += n;
    ++shapes[t];
    return true;
  };
  bool any = true;
  while (any && sampled < params.max_shapes) {
    any = false;
    for (int t = 0; t < kNumTypes && sampled < params.max_shapes; ++t) {
      if (done[t]) continue;
      any = true;
      if (tryShape(t, target[t] - occ[t])) {
        rejections[t] = 0;
        if (occ[t] >= target[t]) done[t] = true;
      } else if (++rejections[t] >= params.max_rejections) {
        done[t] = true;
      }
    }
  }
  int64_t placed = 0;
  for (int t = 0; t < kNumTypes; ++t) placed += occ[t];
  int active = 0;
  for (int t = 0; t < kNumTypes; ++t) active += weights[t] > 0.0 ? 1 : 0;
  int streak = 0;
  while (placed < total_target && active > 0 && sampled < params.max_shapes &&
         streak < params.max_rejections * active) {
    for (int t = 0; t < kNumTypes && placed < total_target && sampled < params.max_shapes;
         ++t) {
      if (weights[t] <= 0.0) continue;
      const int64_t before = occ[t];
      if (tryShape(t, total_target - placed)) {
        placed += occ[t] - before;
        streak = 0;
      } else {
        ++streak;
      }
    }
  }

  GeneratedMap out;
  out.type = "obstacles";
  out.box = box;
  out.points = grid.occupiedCenters();
  out.info["occupancy_target"] = static_cast<double>(total_target) / voxels;
  out.info["occupancy"] = static_cast<double>(placed) / voxels;
  out.info["shapes_sampled"] = sampled;
  out.info["shapes_rejected"] = rejected;
  const auto& names = obstacleTypeNames();
  for (int t = 0; t < kNumTypes; ++t) {
    out.info["target_" + names[t]] = static_cast<double>(target[t]) / voxels;
    out.info["occupancy_" + names[t]] = static_cast<double>(occ[t]) / voxels;
    out.info["shapes_" + names[t]] = static_cast<double>(shapes[t]);
  }
  return Result<GeneratedMap>::success(std::move(out));
}

}  // namespace quadplan
