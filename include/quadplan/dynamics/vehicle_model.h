// The one vehicle model: physical parameters of a quadrotor (defaults: Falcon 250 v2, GUIDE §5)
// and what follows from them (collective thrust limits, hover speed, rotor geometry). Planners,
// checks, the tracker, the simulator and the onboard bridge all read it from here; nothing
// restates a vehicle fact. Body frame FLU (x forward, y left, z up), world frame ENU.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>

#include "quadplan/core/types.h"

namespace quadplan {

struct VehicleModel {
  double mass = 1.5;                            // [kg]
  Vec3 inertia = Vec3(6.7e-3, 7.0e-3, 6.3e-3);  // [kg m^2] principal moments (diagonal)
  double thrust_coefficient = 2.63e-8;          // [N/RPM^2] k_f: rotor thrust = k_f rpm^2
  double moment_coefficient = 2.8e-10;          // [N m/RPM^2] k_m: drag moment = k_m rpm^2
  double arm_length = 0.125;                    // [m] rotor hub distance from the centre
  double motor_time_constant = 0.05;            // [s] first-order rotor speed lag
  double rpm_min = 1500.0;                      // [RPM] idle speed while armed
  double rpm_max = 17096.0;                     // [RPM] full throttle
  std::string layout = "x";                     // "x" or "+" (see rotorPositions())
  Vec3 drag_coefficient = Vec3::Zero();         // [N s/m] linear drag per body axis
  double gravity = 9.81;                        // [m/s^2]
  double radius = 0.2;                          // [m] collision sphere (paper §V-A)

  template <class V>
  void visit(V& v) {
    v("mass", mass, "kg", "vehicle mass");
    v("inertia", inertia, "kg m^2", "principal moments of inertia (body x, y, z)");
    v("thrust_coefficient", thrust_coefficient, "N/RPM^2", "rotor thrust = k_f rpm^2");
    v("moment_coefficient", moment_coefficient, "N m/RPM^2", "rotor drag moment = k_m rpm^2");
    v("arm_length", arm_length, "m", "distance from the centre to each rotor hub");
    v("motor_time_constant", motor_time_constant, "s", "first-order rotor speed time constant");
    v("rpm_min", rpm_min, "RPM", "idle rotor speed while armed");
    v("rpm_max", rpm_max, "RPM", "maximum rotor speed");
    v("layout", layout, "", "rotor layout: 'x' or '+'");
    v("drag_coefficient", drag_coefficient, "N s/m", "linear drag per body axis (0 = off)");
    v("gravity", gravity, "m/s^2", "gravitational acceleration (0 for free-space tests)");
    v("radius", radius, "m", "radius of the sphere that must stay clear of obstacles");
  }
  // "" when valid. Besides ranges, checks that the vehicle can hover: 4 k_f rpm_max^2 must
  // exceed m g, and the hover speed must lie inside [rpm_min, rpm_max].
  std::string validate() const;

  double weight() const { return mass * gravity; }                                  // [N]
  double maxRotorThrust() const { return thrust_coefficient * rpm_max * rpm_max; }  // [N]
  double minRotorThrust() const { return thrust_coefficient * rpm_min * rpm_min; }  // [N]
  double maxTotalThrust() const { return 4.0 * maxRotorThrust(); }                  // [N]
  double minTotalThrust() const { return 4.0 * minRotorThrust(); }                  // [N]
  // Rotor speed at which the four rotors carry the weight [RPM] (11 830 for the defaults).
  double hoverRpm() const;
  Eigen::Matrix3d inertiaMatrix() const { return inertia.asDiagonal(); }
};

// Rotor geometry. Rotor i sits at angle theta_i = i * 90 deg ('+') or 45 + i * 90 deg ('x')
// from the body x axis, counter-clockwise seen from above:
//   '+': 0 front, 1 left, 2 back, 3 right;  'x': 0 front-left, 1 back-left, 2 back-right,
//   3 front-right.
// Spin: rotors 0 and 2 turn counter-clockwise seen from above (their drag moment on the body
// is -z), rotors 1 and 3 clockwise (+z). Thrust is along body +z.
struct RotorGeometry {
  std::array<Vec3, 4> position;  // [m] hub positions in the body frame
  std::array<double, 4> spin;    // +1: drag moment along +z body, -1: along -z
  // Maps rotor thrusts f [N] to the body wrench [F_z, M_x, M_y, M_z] (N, N m).
  Eigen::Matrix4d allocation;
  Eigen::Matrix4d allocation_inverse;
};

// Geometry for a validated VehicleModel (layout "x" or "+").
RotorGeometry rotorGeometry(const VehicleModel& p);

}  // namespace quadplan
