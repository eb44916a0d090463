#include "quadplan/backend/altro/problem.h"

#include <algorithm>
#include <cmath>

namespace quadplan {
namespace altro {

std::string AltroParams::validate() const {
  std::string e = checkRanges(*this);
  if (!e.empty()) return "altro: " + e;
  if (reg_min > reg_max) return "altro: reg_min must be <= reg_max";
  if (penalty_initial > penalty_max) return "altro: penalty_initial must be <= penalty_max";
  if (acceptable_tol < constraint_tol) return "altro: acceptable_tol must be >= constraint_tol";
  e = check.validate();
  if (!e.empty()) return "altro: " + e;
  return "";
}

std::string knotPolytopes(const Corridor& corridor, int N, double dt,
                          const std::vector<Vec3>& reference, std::vector<Polytope>* out,
                          std::vector<bool>* switch_knots) {
  const int np = static_cast<int>(corridor.size());
  if (np == 0) return "empty corridor";
  if (corridor.time_windows.size() != corridor.size())
    return "the corridor has no time windows (the reference must be timed)";
  if (static_cast<int>(reference.size()) != N + 1) return "reference size is not N + 1";
  const double t_origin = corridor.time_windows.front().first;
  auto knotOf = [&](double t) {
    return std::clamp(static_cast<int>(std::lround((t - t_origin) / dt)), 0, N);
  };
  // switch_knot[j]: the knot that lies in polytopes j and j + 1 (their intersection). Polytope
  // j alone holds the knots between switch_knot[j - 1] and switch_knot[j]. Of the knots in both
  // time windows, the switch is the one whose reference position is deepest inside both
  // polytopes; only it is held to the overlap. (Holding every knot of the windows' overlap
  // to the intersection, as before, asked a slower or lagging trajectory to stay inside a thin
  // overlap for the whole overlap time: the AL loop stalled there after SST and MPL.)
  std::vector<int> switch_knot(np, N);
  int prev = 0;
  for (int j = 0; j + 1 < np; ++j) {
    const auto& wa = corridor.time_windows[j];
    const auto& wb = corridor.time_windows[j + 1];
    const double lo = wb.first - 1e-9, hi = wa.second + 1e-9;
    int best = -1;
    double best_depth = -INFINITY;
    for (int k = prev; k <= N; ++k) {
      const double t = t_origin + k * dt;
      if (t < lo) continue;
      if (t > hi) break;
      const double depth = -std::max(corridor.polytopes[j].violation(reference[k]),
                                     corridor.polytopes[j + 1].violation(reference[k]));
      if (depth > best_depth) best_depth = depth, best = k;
    }
    // No knot in both windows (a gap, or a window shorter than dt): the knot nearest to the
    // middle of the two windows' boundary.
    if (best < 0) best = std::max(prev, knotOf(0.5 * (wa.second + wb.first)));
    switch_knot[j] = prev = best;
  }
  out->assign(N + 1, Polytope());
  std::vector<bool> started(N + 1, false);
  int first = 0;
  for (int j = 0; j < np; ++j) {
    for (int k = first; k <= switch_knot[j]; ++k) {
      Polytope& P = (*out)[k];
      P = started[k] ? intersect(P, corridor.polytopes[j]) : corridor.polytopes[j];
      started[k] = true;
    }
    first = switch_knot[j];
  }
  if (switch_knots) {
    switch_knots->assign(N + 1, false);
    for (int j = 0; j + 1 < np; ++j) (*switch_knots)[switch_knot[j]] = true;
  }
  return "";
}

std::vector<Vec3> derivedVelocities(const std::vector<Vec3>& p, double dt, double window) {
  const int n = static_cast<int>(p.size());
  std::vector<Vec3> v(n, Vec3::Zero());
  if (n < 2) return v;
  for (int k = 1; k + 1 < n; ++k) v[k] = (p[k + 1] - p[k - 1]) / (2.0 * dt);
  const int h = static_cast<int>(std::lround(0.5 * window / dt));
  if (h <= 0) return v;
  // Prefix sums: the mean over [k - r, k + r] with r = min(h, distance to an end), so the
  // window stays centred (no lag) and the end values stay what they are.
  std::vector<Vec3> S(n + 1, Vec3::Zero());
  for (int k = 0; k < n; ++k) S[k + 1] = S[k] + v[k];
  std::vector<Vec3> out(n);
  for (int k = 0; k < n; ++k) {
    const int r = std::min({h, k, n - 1 - k});
    out[k] = (S[k + r + 1] - S[k - r]) / (2 * r + 1);
  }
  return out;
}

namespace {
// Linear interpolation of the timed path at t (clamped).
void sampleReference(const Path& path, double t, Vec3* p, Vec3* v) {
  const auto& T = path.times;
  if (t <= T.front()) {
    *p = path.positions.front();
    *v = path.velocities.empty() ? Vec3::Zero() : path.velocities.front();
    return;
  }
  if (t >= T.back()) {
    *p = path.positions.back();
    *v = Vec3::Zero();
    return;
  }
  const size_t i = std::upper_bound(T.begin(), T.end(), t) - T.begin();  // T[i-1] <= t < T[i]
  const double span = T[i] - T[i - 1];
  const double s = span > 0.0 ? (t - T[i - 1]) / span : 1.0;
  *p = (1 - s) * path.positions[i - 1] + s * path.positions[i];
  *v = path.velocities.empty() ? Vec3::Zero()
                               : Vec3((1 - s) * path.velocities[i - 1] + s * path.velocities[i]);
}
}  // namespace

std::string AltroProblem::setup(const BackEndInput& input, const AltroParams& params) {
  const Path& ref = input.reference;
  if (!ref.timed() || ref.size() < 2) return "the reference must be timed with >= 2 points";
  const double T = ref.times.back() - ref.times.front();
  if (!(T > 0.0) || !std::isfinite(T)) return "the reference has no positive duration";
  // A reference that ends moving (SST) gets knots appended so the vehicle can come to rest
  // at the goal: twice the time to brake from the end speed at half a_max, plus 1 s, with the
  // reference held at the goal (at rest) over them.
  const double v_end = ref.velocities.empty() ? 0.0 : ref.velocities.back().norm();
  const double t_rest =
      v_end > 0.05 ? 2.0 * v_end / (0.5 * std::max(input.limits.a_max, 0.1)) + 1.0 : 0.0;
  const int N = std::max(2, static_cast<int>(std::ceil((T + t_rest) / params.dt - 1e-9)));
  std::vector<StateVec> xr(N + 1);
  const QuadModel model(input.vehicle);
  for (int k = 0; k <= N; ++k) {
    Vec3 p, v;
    sampleReference(ref, ref.times.front() + k * params.dt, &p, &v);
    xr[k] = model.hoverState(p);
    xr[k].segment<3>(kV) = v;
  }
  xr[N].segment<3>(kP) = input.goal.pos;
  xr[N].segment<3>(kV).setZero();
  // A polyline with time stamps (JPS, RRT*: no or all-zero velocities): velocities from its
  // knot positions, at rest at both ends (the front-ends' timing starts and ends at rest).
  bool has_velocity = false;
  for (const Vec3& v : ref.velocities) has_velocity |= v.squaredNorm() > 1e-12;
  if (!has_velocity && params.reference_velocity_smoothing > 0.0) {
    std::vector<Vec3> pk(N + 1);
    for (int k = 0; k <= N; ++k) pk[k] = xr[k].segment<3>(kP);
    const std::vector<Vec3> vk =
        derivedVelocities(pk, params.dt, params.reference_velocity_smoothing);
    for (int k = 0; k <= N; ++k) xr[k].segment<3>(kV) = vk[k];
  }
  std::vector<Polytope> polys;
  std::vector<Vec3> ref_positions(N + 1);
  for (int k = 0; k <= N; ++k) ref_positions[k] = xr[k].segment<3>(kP);
  std::vector<bool> switch_knots;
  std::string e =
      knotPolytopes(input.corridor, N, params.dt, ref_positions, &polys, &switch_knots);
  if (!e.empty()) return e;
  // Start: the given position and velocity, attitude that produces the start acceleration
  // (yaw 0), at rest in rotation.
  StateVec x0 = model.hoverState(input.start.pos);
  x0.segment<3>(kV) = input.start.vel;
  const Vec3 thrust_dir = input.start.acc + Vec3(0, 0, input.vehicle.gravity);
  if (thrust_dir.norm() > 1e-6) {
    const Eigen::Quaterniond q = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), thrust_dir);
    x0.segment<4>(kQ) << q.w(), q.x(), q.y(), q.z();
  }
  return setupDirect(input.vehicle, params, x0, input.goal.pos, std::move(xr), std::move(polys),
                     input.limits.v_max, switch_knots);
}

std::string AltroProblem::setupDirect(const VehicleModel& vehicle, const AltroParams& params,
                                      const StateVec& start, const Vec3& goal,
                                      std::vector<StateVec> reference,
                                      std::vector<Polytope> knot_polytopes, double v_max,
                                      const std::vector<bool>& switch_knots) {
  if (reference.size() < 3 || knot_polytopes.size() != reference.size())
    return "reference and knot polytopes must have N + 1 >= 3 entries";
  if (!switch_knots.empty() && switch_knots.size() != reference.size())
    return "switch_knots must be empty or have N + 1 entries";
  if (!start.allFinite() || !goal.allFinite()) return "non-finite start or goal";
  params_ = params;
  model_ = QuadModel(vehicle);
  n_ = static_cast<int>(reference.size()) - 1;
  start_ = start;
  goal_ = goal;
  ref_ = std::move(reference);
  polys_ = std::move(knot_polytopes);
  // Faces shrunk by corridor_margin, with two exceptions that keep what must be met
  // strictly inside the shrunk face:
  // - At a switch knot (the intersection of two consecutive polytopes) by at most half the
  //   reference position's distance to the face: where the two overlap by less than twice the
  //   margin, the full margin leaves an empty or sliver cell and the AL loop stalls a few mm
  //   outside it (SST references on obstacle maps).
  // - At the knots of the first polytope (before the first switch knot), a face that passes
  //   within twice the margin of the start (or less than the margin outside it) by at most
  //   half the smaller of the start's and the reference's distance to it. The start is the end
  //   point of the corridor's first seed segment, which lies on its ellipsoid, so a face can
  //   pass through it, and faces drawn at obstacles on both sides can pinch the polytope's tip
  //   to a slab thinner than twice the margin (1.8 cm at `generate obstacles --seed
  //   1799170003`'s start). x_0 is fixed and at rest: with the full margin, knot 1 (or 2) had
  //   to be where the slab is 4 cm thick, which the vehicle cannot reach in 0.1-0.2 s while
  //   the reference (at speed from t = 0) is already there, and the AL loop stalled at knot 1
  //   or 2. Half the smaller distance keeps the start, the reference and the segment between
  //   them inside (each face is linear along it). The goal is not pinned (terminal box, time
  //   to stop) and keeps the full margin (relaxing its faces too only perturbed other solves).
  // Elsewhere the full margin stays (relaxed at every knot and face, trajectories grazed
  // faces the corridor draws at obstacles: a map collision after dispersion). The post-check
  // tests the unshrunk corridor (within corridor_tol).
  const double m = params.corridor_margin;
  int first_switch = n_;
  for (int k = 0; k <= n_ && !switch_knots.empty(); ++k)
    if (switch_knots[k]) first_switch = std::min(first_switch, k);
  const Vec3 p0 = start_.segment<3>(kP);
  for (int k = 0; k <= n_; ++k) {
    Polytope& P = polys_[k];
    const bool at_switch = !switch_knots.empty() && switch_knots[k];
    const Vec3 pr = ref_[k].segment<3>(kP);
    for (int i = 0; i < P.numFaces(); ++i) {
      const double d_ref = P.b(i) - P.A.row(i).dot(pr);
      double d = at_switch ? d_ref : INFINITY;
      if (k >= 1 && k < first_switch) {
        const double d_start = P.b(i) - P.A.row(i).dot(p0);
        if (d_start > -m && d_start < 2.0 * m) d = std::min({d, d_start, d_ref});
      }
      P.b(i) -= std::clamp(0.5 * d, 0.0, m);
    }
  }
  f_min_ = vehicle.minRotorThrust();
  f_max_ = vehicle.maxRotorThrust();
  const double s = 1.0 - params.limit_margin;
  // The speed bound leaves the same headroom above the reference's top speed v_ref (up to
  // v_max): a kinodynamic reference near v_max (SST) cannot be followed at (1 - limit_margin)
  // v_max, least of all where the vehicle has to catch up after a corner, so the knots fall
  // behind the time windows of their polytopes and the AL loop stalls 2-3 cm outside a face.
  // The post-check allows relative_tol above v_max between the knots.
  double v_ref = 0.0;
  for (const StateVec& x : ref_) v_ref = std::max(v_ref, x.segment<3>(kV).norm());
  v_bound_ = std::min(v_max, std::max(s * v_max, v_ref / s));
  w_bound_ = s * params.max_body_rate;
  cos_tilt_ = std::cos(s * params.max_tilt);
  w_state_.setZero();
  w_state_.segment<3>(kP).setConstant(params.weight_position);
  w_state_.segment<4>(kQ).setConstant(params.weight_attitude);
  w_state_.segment<3>(kV).setConstant(params.weight_velocity);
  w_state_.segment<3>(kW).setConstant(params.weight_body_rate);
  w_terminal_ = params.weight_terminal * w_state_;
  w_input_.setConstant(params.weight_input);
  finishSetup();
  return "";
}

void AltroProblem::finishSetup() {
  rows_.assign(n_ + 1, 0);
  for (int k = 0; k < n_; ++k)
    rows_[k] = 8 + (k >= 1 ? polys_[k].numFaces() + (params_.speed_bound ? 1 : 0) + 2 : 0);
  rows_[n_] = 6 + 6 + polys_[n_].numFaces() + 1;
}

double AltroProblem::cost(int k, const StateVec& x, const InputVec& u, StateVec* gx,
                          InputVec* gu) const {
  const StateVec dx = x - ref_[k];
  const StateVec& W = stateWeights(k);
  double J = 0.5 * dx.dot(W.cwiseProduct(dx));
  if (gx) *gx = W.cwiseProduct(dx);
  if (k < n_) {
    const InputVec du = u - model_.hoverInput();
    J += 0.5 * du.dot(w_input_.cwiseProduct(du));
    if (gu) *gu = w_input_.cwiseProduct(du);
  } else if (gu) {
    gu->setZero();
  }
  return J;
}

void AltroProblem::constraints(int k, const StateVec& x, const InputVec& u, Eigen::VectorXd* cp,
                               Eigen::MatrixXd* cx, Eigen::MatrixXd* cu) const {
  Eigen::VectorXd& c = *cp;
  if (cx) cx->setZero();
  if (cu) cu->setZero();
  int r = 0;
  const Vec3 p = x.segment<3>(kP), v = x.segment<3>(kV), w = x.segment<3>(kW);
  const double qx = x(kQ + 1), qy = x(kQ + 2);
  auto stateRows = [&](bool rate_and_speed) {
    const Polytope& P = polys_[k];
    for (int i = 0; i < P.numFaces(); ++i, ++r) {
      c(r) = P.A.row(i).dot(p) - P.b(i);
      if (cx) cx->block<1, 3>(r, kP) = P.A.row(i);
    }
    if (rate_and_speed) {
      if (params_.speed_bound) {
        c(r) = v.squaredNorm() - v_bound_ * v_bound_;
        if (cx) cx->block<1, 3>(r, kV) = 2.0 * v.transpose();
        ++r;
      }
      c(r) = w.squaredNorm() - w_bound_ * w_bound_;
      if (cx) cx->block<1, 3>(r, kW) = 2.0 * w.transpose();
      ++r;
    }
    c(r) = cos_tilt_ - (1.0 - 2.0 * (qx * qx + qy * qy));  // cos(tilt) = 1 - 2(qx^2 + qy^2)
    if (cx) {
      (*cx)(r, kQ + 1) = 4.0 * qx;
      (*cx)(r, kQ + 2) = 4.0 * qy;
    }
    ++r;
  };
  if (k < n_) {
    for (int i = 0; i < 4; ++i, r += 2) {
      c(r) = f_min_ - u(i);
      c(r + 1) = u(i) - f_max_;
      if (cu) {
        (*cu)(r, i) = -1.0;
        (*cu)(r + 1, i) = 1.0;
      }
    }
    if (k >= 1) stateRows(true);
  } else {
    for (int i = 0; i < 3; ++i, ++r) {
      c(r) = v(i);
      if (cx) (*cx)(r, kV + i) = 1.0;
    }
    for (int i = 0; i < 3; ++i, ++r) {
      c(r) = w(i);
      if (cx) (*cx)(r, kW + i) = 1.0;
    }
    for (int i = 0; i < 3; ++i, r += 2) {
      c(r) = p(i) - goal_(i) - params_.goal_tolerance;
      c(r + 1) = goal_(i) - p(i) - params_.goal_tolerance;
      if (cx) {
        (*cx)(r, kP + i) = 1.0;
        (*cx)(r + 1, kP + i) = -1.0;
      }
    }
    stateRows(false);
  }
}

double AltroProblem::addAlExpansion(int k, const StateVec& x, const InputVec& u,
                                    const Eigen::VectorXd& lambda, const Eigen::VectorXd& mu,
                                    Eigen::VectorXd* cp, StateVec* gx, InputVec* gu, MatXX* Hxx,
                                    MatUU* Huu, bool c_current) const {
  if (!c_current) constraints(k, x, u, cp);
  const Eigen::VectorXd& c = *cp;
  const int ne = numEqualities(k);
  double al = 0.0;
  // Multiplier estimate y and curvature h of row r (PHR for inequalities).
  auto term = [&](int r, double* y, double* h) {
    const double lam = lambda(r), m = mu(r), yb = lam + m * c(r);
    if (r < ne) {
      al += lam * c(r) + 0.5 * m * c(r) * c(r);
      *y = yb;
      *h = m;
    } else if (yb > 0.0) {
      al += (yb * yb - lam * lam) / (2.0 * m);
      *y = yb;
      *h = m;
    } else {
      if (lam != 0.0) al -= lam * lam / (2.0 * m);
      *y = 0.0;
      *h = 0.0;
    }
  };
  double y, h;
  int r = 0;
  // A row with gradient a on the n-block of x starting at index i0.
  auto blockRow = [&](int i0, int n, const double* a) {
    term(r++, &y, &h);
    if (y == 0.0 && h == 0.0) return;
    for (int i = 0; i < n; ++i) {
      (*gx)(i0 + i) += y * a[i];
      for (int j = 0; j < n; ++j) (*Hxx)(i0 + i, i0 + j) += h * a[i] * a[j];
    }
  };
  auto stateRows = [&](bool rate_and_speed) {
    const Polytope& P = polys_[k];
    for (int i = 0; i < P.numFaces(); ++i) {
      const double a[3] = {P.A(i, 0), P.A(i, 1), P.A(i, 2)};
      blockRow(kP, 3, a);
    }
    if (rate_and_speed) {
      if (params_.speed_bound) {
        const double a[3] = {2 * x(kV), 2 * x(kV + 1), 2 * x(kV + 2)};
        blockRow(kV, 3, a);
      }
      const double a[3] = {2 * x(kW), 2 * x(kW + 1), 2 * x(kW + 2)};
      blockRow(kW, 3, a);
    }
    const double a[2] = {4 * x(kQ + 1), 4 * x(kQ + 2)};
    blockRow(kQ + 1, 2, a);
  };
  if (k < n_) {
    for (int i = 0; i < 4; ++i) {
      for (const double sign : {-1.0, 1.0}) {
        term(r++, &y, &h);
        (*gu)(i) += y * sign;
        (*Huu)(i, i) += h;
      }
    }
    if (k >= 1) stateRows(true);
  } else {
    const double one = 1.0, minus = -1.0;
    for (int i = 0; i < 3; ++i) blockRow(kV + i, 1, &one);
    for (int i = 0; i < 3; ++i) blockRow(kW + i, 1, &one);
    for (int i = 0; i < 3; ++i) {
      blockRow(kP + i, 1, &one);
      blockRow(kP + i, 1, &minus);
    }
    stateRows(false);
  }
  return al;
}

double AltroProblem::maxViolation(const std::vector<StateVec>& X,
                                  const std::vector<InputVec>& U, int* knot, int* row) const {
  double worst = 0.0;
  Eigen::VectorXd c;
  for (int k = 0; k <= n_; ++k) {
    c.resize(rows_[k]);
    constraints(k, X[k], k < n_ ? U[k] : InputVec::Zero().eval(), &c);
    const int ne = numEqualities(k);
    for (int i = 0; i < c.size(); ++i) {
      const double v = i < ne ? std::abs(c(i)) : c(i);
      if (v > worst) {
        worst = v;
        if (knot) *knot = k;
        if (row) *row = i;
      }
    }
  }
  return worst;
}

double AltroProblem::totalCost(const std::vector<StateVec>& X,
                               const std::vector<InputVec>& U) const {
  double J = 0.0;
  for (int k = 0; k <= n_; ++k) J += cost(k, X[k], k < n_ ? U[k] : InputVec::Zero().eval());
  return J;
}

}  // namespace altro
}  // namespace quadplan
