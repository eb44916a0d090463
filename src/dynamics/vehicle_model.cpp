#include "quadplan/dynamics/vehicle_model.h"

#include <Eigen/LU>
#include <cmath>
#include <sstream>

namespace quadplan {

namespace {
bool positive(double x) { return std::isfinite(x) && x > 0.0; }
}  // namespace

std::string VehicleModel::validate() const {
  std::ostringstream os;
  if (!positive(mass)) return "vehicle.mass must be positive";
  for (int i = 0; i < 3; ++i)
    if (!positive(inertia(i))) return "vehicle.inertia entries must be positive";
  if (!positive(thrust_coefficient)) return "vehicle.thrust_coefficient must be positive";
  // k_m = 0 would leave yaw uncontrollable (singular allocation).
  if (!positive(moment_coefficient)) return "vehicle.moment_coefficient must be positive";
  if (!positive(arm_length)) return "vehicle.arm_length must be positive";
  if (!positive(motor_time_constant)) return "vehicle.motor_time_constant must be positive";
  if (!std::isfinite(rpm_min) || rpm_min < 0.0) return "vehicle.rpm_min must be >= 0";
  if (!std::isfinite(rpm_max) || rpm_max <= rpm_min) return "vehicle.rpm_max must exceed rpm_min";
  if (layout != "x" && layout != "+")
    return "vehicle.layout must be 'x' or '+' (got '" + layout + "')";
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(drag_coefficient(i)) || drag_coefficient(i) < 0.0)
      return "vehicle.drag_coefficient entries must be >= 0";
  if (!std::isfinite(gravity) || gravity < 0.0) return "vehicle.gravity must be >= 0";
  if (!std::isfinite(radius) || radius < 0.0) return "vehicle.radius must be >= 0";
  // The authors' launch files paired a 1.5 kg mass with rotor limits that cannot lift it:
  // refuse such a vehicle instead of simulating a crash.
  if (maxTotalThrust() <= weight()) {
    os << "vehicle cannot hover: max total thrust 4 k_f rpm_max^2 = " << maxTotalThrust()
       << " N does not exceed the weight m g = " << weight() << " N";
    return os.str();
  }
  if (hoverRpm() < rpm_min) {
    os << "vehicle cannot hover: hover speed " << hoverRpm() << " RPM is below rpm_min " << rpm_min;
    return os.str();
  }
  return "";
}

double VehicleModel::hoverRpm() const { return std::sqrt(weight() / (4.0 * thrust_coefficient)); }

RotorGeometry rotorGeometry(const VehicleModel& p) {
  RotorGeometry g;
  const double offset = p.layout == "x" ? M_PI / 4.0 : 0.0;
  const double yaw_ratio = p.moment_coefficient / p.thrust_coefficient;  // [m]
  for (int i = 0; i < 4; ++i) {
    const double a = offset + i * M_PI / 2.0;
    g.position[i] = Vec3(p.arm_length * std::cos(a), p.arm_length * std::sin(a), 0.0);
    g.spin[i] = (i % 2 == 0) ? -1.0 : 1.0;
    // Thrust f e3 at r gives the moment r x f e3 = f (r_y, -r_x, 0); drag adds spin k_m/k_f f.
    g.allocation(0, i) = 1.0;
    g.allocation(1, i) = g.position[i].y();
    g.allocation(2, i) = -g.position[i].x();
    g.allocation(3, i) = g.spin[i] * yaw_ratio;
  }
  g.allocation_inverse = g.allocation.inverse();
  return g;
}

}  // namespace quadplan
