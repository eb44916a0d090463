// Control allocation: collective thrust + body moment -> rotor speeds, with saturation that
// keeps the collective thrust first, then roll/pitch, then yaw.
#pragma once

#include <Eigen/Core>

#include "quadplan/dynamics/vehicle_model.h"

namespace quadplan {

using Vec4 = Eigen::Vector4d;

struct MixResult {
  Vec4 rpm = Vec4::Zero();      // [RPM] rotor speed commands, each in [rpm_min, rpm_max]
  Vec4 thrusts = Vec4::Zero();  // [N] per rotor thrusts k_f rpm^2
  double thrust = 0.0;          // [N] collective thrust actually allocated
  Vec3 moment = Vec3::Zero();   // [N m] body moment actually allocated
  bool saturated = false;       // true if the request was not met exactly
};

class Mixer {
 public:
  Mixer() = default;
  // `p` must be valid (VehicleModel::validate() == "").
  explicit Mixer(const VehicleModel& p);

  // Allocation with priorities: (1) the collective thrust, clamped to [4 f_min, 4 f_max];
  // (2) the roll/pitch moment, scaled down along its direction until every rotor fits in
  // [f_min, f_max]; (3) the yaw moment, scaled the same way in what is left. Moment columns of
  // the allocation sum to zero over rotors, so (2) and (3) never change the thrust.
  MixResult mix(double thrust, const Vec3& moment) const;

  // Body wrench [F_z, M_x, M_y, M_z] produced by rotor speeds [RPM].
  Vec4 wrench(const Vec4& rpm) const;

  const RotorGeometry& geometry() const { return geom_; }

 private:
  RotorGeometry geom_;
  double kf_ = 0.0;
  double f_min_ = 0.0, f_max_ = 0.0;  // [N] per rotor
};

}  // namespace quadplan
