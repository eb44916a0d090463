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
                          std::vector<Polytope>* out) {
  const size_t np = corridor.size();
  if (np == 0) return "empty corridor";
  if (corridor.time_windows.size() != np)
    return "the corridor has no time windows (the reference must be timed)";
  const double t_origin = corridor.time_windows.front().first;
  std::vector<std::vector<size_t>> sets(N + 1);
  for (int k = 0; k <= N; ++k) {
    const double t = t_origin + k * dt;
    for (size_t j = 0; j < np; ++j) {
      const auto& w = corridor.time_windows[j];
      if (t >= w.first - 1e-9 && t <= w.second + 1e-9) sets[k].push_back(j);
    }
    if (sets[k].empty()) {  // past the last window or in a gap: the nearest window
      size_t best = 0;
      double best_d = INFINITY;
      for (size_t j = 0; j < np; ++j) {
        const auto& w = corridor.time_windows[j];
        const double d = std::max(w.first - t, t - w.second);
        if (d < best_d) best_d = d, best = j;
      }
      sets[k].push_back(best);
    }
  }
  for (int k = 0; k < N; ++k) {
    bool shared = false;
    for (size_t a : sets[k])
      shared |= std::find(sets[k + 1].begin(), sets[k + 1].end(), a) != sets[k + 1].end();
    if (!shared) sets[k].push_back(sets[k + 1].front());
  }
  out->assign(N + 1, Polytope());
  for (int k = 0; k <= N; ++k) {
    Polytope p = corridor.polytopes[sets[k].front()];
    for (size_t i = 1; i < sets[k].size(); ++i) p = intersect(p, corridor.polytopes[sets[k][i]]);
    (*out)[k] = p;
  }
  return "";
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
  std::vector<Polytope> polys;
  const std::string e = knotPolytopes(input.corridor, N, params.dt, &polys);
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
                     input.limits.v_max);
}

std::string AltroProblem::setupDirect(const VehicleModel& vehicle, const AltroParams& params,
                                      const StateVec& start, const Vec3& goal,
                                      std::vector<StateVec> reference,
                                      std::vector<Polytope> knot_polytopes, double v_max) {
  if (reference.size() < 3 || knot_polytopes.size() != reference.size())
    return "reference and knot polytopes must have N + 1 >= 3 entries";
  if (!start.allFinite() || !goal.allFinite()) return "non-finite start or goal";
  params_ = params;
  model_ = QuadModel(vehicle);
  n_ = static_cast<int>(reference.size()) - 1;
  start_ = start;
  goal_ = goal;
  ref_ = std::move(reference);
  polys_ = std::move(knot_polytopes);
  // Faces shrunk by corridor_margin, but never past the reference position of the knot:
  // where two consecutive polytopes overlap by less than twice the margin (a knot in both
  // windows gets their intersection), the full margin leaves an empty or sliver cell, and the
  // AL loop stalls a few mm outside it (SST references on obstacle maps). The post-check
  // tests the unshrunk corridor (within corridor_tol), so the margin is a preference only.
  for (int k = 0; k <= n_; ++k) {
    Polytope& P = polys_[k];
    const Vec3 pr = ref_[k].segment<3>(kP);
    for (int i = 0; i < P.numFaces(); ++i)
      P.b(i) -= std::clamp(P.b(i) - P.A.row(i).dot(pr), 0.0, params.corridor_margin);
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
                                    MatUU* Huu) const {
  constraints(k, x, u, cp);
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
      al -= lam * lam / (2.0 * m);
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
