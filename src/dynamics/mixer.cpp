#include "quadplan/dynamics/mixer.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace quadplan {

namespace {
// Largest s in [0, 1] with lo <= base + s d <= hi componentwise (base inside [lo, hi]).
double feasibleScale(const Vec4& base, const Vec4& d, double lo, double hi) {
  double s = 1.0;
  for (int i = 0; i < 4; ++i) {
    if (d(i) > 0.0) s = std::min(s, (hi - base(i)) / d(i));
    if (d(i) < 0.0) s = std::min(s, (lo - base(i)) / d(i));
  }
  return std::max(0.0, s);
}
}  // namespace

Mixer::Mixer(const VehicleModel& p)
    : geom_(rotorGeometry(p)),
      kf_(p.thrust_coefficient),
      f_min_(p.minRotorThrust()),
      f_max_(p.maxRotorThrust()) {}

MixResult Mixer::mix(double thrust, const Vec3& moment) const {
  MixResult r;
  bool sat = false;
  if (!std::isfinite(thrust)) thrust = 4.0 * f_min_;
  const double F = std::clamp(thrust, 4.0 * f_min_, 4.0 * f_max_);
  sat = sat || F != thrust;
  const Vec4 base = Vec4::Constant(F / 4.0);
  const Vec3 m = moment.allFinite() ? moment : Vec3::Zero();
  const Vec4 d_rp = geom_.allocation_inverse * Vec4(0.0, m.x(), m.y(), 0.0);
  const Vec4 d_yaw = geom_.allocation_inverse * Vec4(0.0, 0.0, 0.0, m.z());
  const double s_rp = feasibleScale(base, d_rp, f_min_, f_max_);
  const Vec4 f_rp = base + s_rp * d_rp;
  const double s_yaw = feasibleScale(f_rp, d_yaw, f_min_, f_max_);
  Vec4 f = f_rp + s_yaw * d_yaw;
  sat = sat || s_rp < 1.0 || s_yaw < 1.0;
  // Round-off may leave f a hair outside the limits.
  for (int i = 0; i < 4; ++i) f(i) = std::clamp(f(i), f_min_, f_max_);
  r.thrusts = f;
  r.rpm = (f / kf_).cwiseSqrt();
  const Vec4 w = geom_.allocation * f;
  r.thrust = w(0);
  r.moment = w.tail<3>();
  r.saturated = sat;
  return r;
}

Vec4 Mixer::wrench(const Vec4& rpm) const { return geom_.allocation * (kf_ * rpm.cwiseAbs2()); }

}  // namespace quadplan
