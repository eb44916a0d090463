// Kinematic limits shared by front-ends, time parametrisation and back-ends.
#pragma once

#include <string>

#include "quadplan/core/params.h"

namespace quadplan {

// Task settings of the paper (§V-A), stated once: the pipeline, the map generator's
// feasibility filter and the flight's goal test default to these. (The vehicle radius is
// VehicleModel::radius.)
constexpr double kDefaultGoalTolerance = 1.0;  // [m] goal region radius
constexpr double kDefaultInflation = 0.3;      // [m] obstacle inflation beyond the vehicle radius

struct DynamicLimits {
  double v_max = 3.0;  // [m/s]
  double a_max = 2.0;  // [m/s^2]
  template <class V>
  void visit(V& v) {
    v("v_max", v_max, "m/s", "maximum speed", ParamRange::greaterThan(0));
    v("a_max", a_max, "m/s^2", "maximum acceleration", ParamRange::greaterThan(0));
  }
  std::string validate() const;
};

}  // namespace quadplan
