// ALTRO-style back-end: finite-difference checks of the model, cost and constraint
// derivatives; hover fixed point; convergence with active corridor and thrust constraints;
// infeasible problems; the Ipopt reference; end to end on generated maps.
#include <gtest/gtest.h>

#include <cmath>

#include "quadplan/backend/altro/altro.h"
#include "quadplan/backend/altro/ipopt_reference.h"
#include "quadplan/backend/altro/solver.h"
#include "quadplan/core/rng.h"
#include "quadplan/dynamics/flatness.h"
#include "quadplan/eval/map_feasibility.h"
#include "quadplan/eval/pipeline.h"
#include "quadplan/eval/flight.h"
#include "quadplan/mapgen/mapgen.h"
#include "altro_test_util.h"
#include "episode_test_util.h"
#include "test_util.h"

using namespace quadplan;
using namespace quadplan::altro;

namespace {

StateVec randomState(Rng& rng) {
  StateVec x;
  for (int i = 0; i < kNx; ++i) x(i) = rng.uniform(-1.0, 1.0);
  x.segment<4>(kQ).normalize();
  return x;
}
InputVec randomInput(Rng& rng) {
  InputVec u;
  for (int i = 0; i < kNu; ++i) u(i) = rng.uniform(1.0, 6.0);
  return u;
}

// Central differences of g: R^n -> R^m at z.
template <class F>
Eigen::MatrixXd numericJacobian(F g, const Eigen::VectorXd& z, double h = 1e-6) {
  const Eigen::VectorXd g0 = g(z);
  Eigen::MatrixXd J(g0.size(), z.size());
  for (int i = 0; i < z.size(); ++i) {
    Eigen::VectorXd zp = z, zm = z;
    zp(i) += h;
    zm(i) -= h;
    J.col(i) = (g(zp) - g(zm)) / (2 * h);
  }
  return J;
}

// Rest-to-rest straight flight from a to b over T (minimum-jerk reference) in one box.
AltroProblem straightProblem(const AltroParams& params, const Vec3& a, const Vec3& b, double T,
                             const Box& box, const VehicleModel& vehicle = VehicleModel(),
                             const Vec3& bulge = Vec3::Zero()) {
  const QuadModel model(vehicle);
  const std::vector<StateVec> ref =
      testing_util::minimumJerkReference(model, params, a, b, T, bulge);
  const int N = static_cast<int>(ref.size()) - 1;
  AltroProblem p;
  EXPECT_EQ(p.setupDirect(vehicle, params, model.hoverState(a), b, ref,
                          std::vector<Polytope>(N + 1, Polytope::fromBox(box)), 3.0),
            "");
  return p;
}

SolveReport solve(const AltroProblem& p, AlIlqrSolver* s) {
  return s->solve(std::vector<InputVec>(p.N(), p.hoverInput()), StopCondition());
}

}  // namespace

TEST(AltroModel, ContinuousAndDiscreteJacobiansMatchFiniteDifferences) {
  const QuadModel model{VehicleModel()};
  Rng rng(3);
  for (int trial = 0; trial < 5; ++trial) {
    const StateVec x = randomState(rng);
    const InputVec u = randomInput(rng);
    MatXX A;
    MatXU B;
    model.f(x, u, &A, &B);
    const auto fx = [&](const Eigen::VectorXd& z) -> Eigen::VectorXd {
      return model.f(StateVec(z), u);
    };
    const auto fu = [&](const Eigen::VectorXd& z) -> Eigen::VectorXd {
      return model.f(x, InputVec(z));
    };
    EXPECT_LT((numericJacobian(fx, x) - A).cwiseAbs().maxCoeff(), 1e-6);
    EXPECT_LT((numericJacobian(fu, u) - B).cwiseAbs().maxCoeff(), 1e-6);
    model.step(x, u, 0.1, &A, &B);
    const auto sx = [&](const Eigen::VectorXd& z) -> Eigen::VectorXd {
      return model.step(StateVec(z), u, 0.1);
    };
    const auto su = [&](const Eigen::VectorXd& z) -> Eigen::VectorXd {
      return model.step(x, InputVec(z), 0.1);
    };
    EXPECT_LT((numericJacobian(sx, x) - A).cwiseAbs().maxCoeff(), 1e-6) << trial;
    EXPECT_LT((numericJacobian(su, u) - B).cwiseAbs().maxCoeff(), 1e-6) << trial;
    EXPECT_NEAR(model.step(x, u, 0.1).segment<4>(kQ).norm(), 1.0, 1e-12);
  }
}

TEST(AltroModel, ErrorStateJacobiansMatchFiniteDifferencesAndTheProjectedStep) {
  const QuadModel model{VehicleModel()};
  Rng rng(5);
  for (int trial = 0; trial < 5; ++trial) {
    const StateVec x = randomState(rng);
    const InputVec u = randomInput(rng);
    MatEE Ae;
    MatEU Be;
    const StateVec xn = model.stepError(x, u, 0.1, &Ae, &Be);
    EXPECT_LT((xn - model.step(x, u, 0.1)).cwiseAbs().maxCoeff(), 1e-14);
    // The error-state map dx -> step(x (+) dx, u) (-) x+, and du -> step(x, u + du) (-) x+.
    const auto ex = [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
      return difference(model.step(retract(x, ErrVec(d)), u, 0.1), xn);
    };
    const auto eu = [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
      return difference(model.step(x, u + InputVec(d), 0.1), xn);
    };
    EXPECT_LT((numericJacobian(ex, ErrVec::Zero()) - Ae).cwiseAbs().maxCoeff(), 1e-6) << trial;
    EXPECT_LT((numericJacobian(eu, InputVec::Zero()) - Be).cwiseAbs().maxCoeff(), 1e-6) << trial;
    MatXX A;
    MatXU B;
    model.step(x, u, 0.1, &A, &B);
    const MatXE E = errorJacobian(x), En = errorJacobian(xn);
    EXPECT_LT((En.transpose() * A * E - Ae).cwiseAbs().maxCoeff(), 1e-12) << trial;
    EXPECT_LT((En.transpose() * B - Be).cwiseAbs().maxCoeff(), 1e-12) << trial;
  }
}

TEST(AltroModel, ErrorStateRetraction) {
  Rng rng(4);
  const StateVec x = randomState(rng);
  const MatXE E = errorJacobian(x);
  // G^T G = I, and E is the derivative of the retraction at 0.
  EXPECT_LT((E.transpose() * E - MatEE::Identity()).cwiseAbs().maxCoeff(), 1e-12);
  const auto r = [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
    return retract(x, ErrVec(d));
  };
  EXPECT_LT((numericJacobian(r, ErrVec::Zero()) - E).cwiseAbs().maxCoeff(), 1e-8);
  ErrVec d;
  for (int i = 0; i < kNe; ++i) d(i) = rng.uniform(-0.3, 0.3);
  EXPECT_LT((difference(retract(x, d), x) - d).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(AltroModel, HoverIsAFixedPoint) {
  for (const char* layout : {"x", "+"}) {
    VehicleModel v;
    v.layout = layout;
    const QuadModel model(v);
    const StateVec x = model.hoverState(Vec3(1, 2, 3));
    EXPECT_LT((model.step(x, model.hoverInput(), 0.1) - x).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT(model.f(x, model.hoverInput()).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(AltroProblem, CostAndConstraintDerivativesMatchFiniteDifferences) {
  AltroParams params;
  const Box box{Vec3(-1, -1, 0), Vec3(4, 1, 2)};
  const AltroProblem p = straightProblem(params, Vec3(0, 0, 1), Vec3(3, 0, 1), 2.0, box);
  Rng rng(5);
  for (int k : {0, 1, p.N() / 2, p.N()}) {
    const StateVec x = randomState(rng);
    const InputVec u = randomInput(rng);
    StateVec gx;
    InputVec gu;
    p.cost(k, x, u, &gx, &gu);
    const auto cx = [&](const Eigen::VectorXd& z) -> Eigen::VectorXd {
      return Eigen::VectorXd::Constant(1, p.cost(k, StateVec(z), u));
    };
    const auto cu = [&](const Eigen::VectorXd& z) -> Eigen::VectorXd {
      return Eigen::VectorXd::Constant(1, p.cost(k, x, InputVec(z)));
    };
    EXPECT_LT((numericJacobian(cx, x).transpose() - gx).cwiseAbs().maxCoeff(), 1e-6) << k;
    EXPECT_LT((numericJacobian(cu, u).transpose() - gu).cwiseAbs().maxCoeff(), 1e-6) << k;
    const int m = p.numConstraints(k);
    ASSERT_GT(m, 0);
    Eigen::VectorXd c(m);
    Eigen::MatrixXd Jx(m, kNx), Ju(m, kNu);
    p.constraints(k, x, u, &c, &Jx, &Ju);
    const auto gxf = [&](const Eigen::VectorXd& z) -> Eigen::VectorXd {
      Eigen::VectorXd v(m);
      p.constraints(k, StateVec(z), u, &v);
      return v;
    };
    const auto guf = [&](const Eigen::VectorXd& z) -> Eigen::VectorXd {
      Eigen::VectorXd v(m);
      p.constraints(k, x, InputVec(z), &v);
      return v;
    };
    EXPECT_LT((numericJacobian(gxf, x) - Jx).cwiseAbs().maxCoeff(), 1e-6) << k;
    EXPECT_LT((numericJacobian(guf, u) - Ju).cwiseAbs().maxCoeff(), 1e-6) << k;
  }
}

TEST(AltroSolver, RestToRestStraightFlightMeetsEveryConstraint) {
  AltroParams params;
  const Box box{Vec3(-1, -1, 0), Vec3(6, 1, 2)};
  const AltroProblem p = straightProblem(params, Vec3(0, 0, 1), Vec3(5, 0, 1), 4.0, box);
  AlIlqrSolver s(p);
  const SolveReport r = solve(p, &s);
  ASSERT_TRUE(r.converged) << r.message;
  EXPECT_LE(r.violation, params.constraint_tol);
  EXPECT_LE(p.maxViolation(s.states(), s.inputs()), params.constraint_tol);
  const StateVec& xN = s.states().back();
  EXPECT_LE((xN.segment<3>(kP) - Vec3(5, 0, 1)).cwiseAbs().maxCoeff(),
            params.goal_tolerance + params.constraint_tol);
  EXPECT_LE(xN.segment<3>(kV).norm(), 1e-3);
  // The dynamics hold exactly (the solver keeps them by rollouts).
  for (int k = 0; k < p.N(); ++k)
    EXPECT_LT((p.model().step(s.states()[k], s.inputs()[k], p.dt()) - s.states()[k + 1])
                  .cwiseAbs()
                  .maxCoeff(),
              1e-12);
  // The knot trajectory passes the shared post-check.
  auto traj = knotTrajectory(p, s.states(), s.inputs());
  ASSERT_TRUE(traj.ok()) << traj.message;
  ASSERT_NE(traj.value.knots(), nullptr);
  EXPECT_EQ(traj.value.knots()->rotor_thrusts.size(), static_cast<size_t>(p.N()));
  Corridor corridor;
  corridor.polytopes.push_back(Polytope::fromBox(box));
  CheckTarget target;
  target.start.pos = Vec3(0, 0, 1);
  target.goal.pos = Vec3(5, 0, 1);
  target.corridor = &corridor;
  const auto check = checkTrajectory(traj.value, target, TrajectoryLimits(), params.check);
  EXPECT_TRUE(check.ok) << check.message;
}

TEST(AltroSolver, CorridorAndThrustConstraintsActiveAndSatisfied) {
  // The reference bulges 1 m sideways (y) out of a 0.6 m wide box: the y <= 0.3 face must be
  // active. The vehicle's rotors reach only 1.25 m g in total and the reference climbs 3 m in
  // 2.5 s: the upper thrust bound must be active.
  VehicleModel weak;
  weak.rpm_max = std::sqrt(1.25 * weak.weight() / 4.0 / weak.thrust_coefficient);
  ASSERT_EQ(weak.validate(), "");
  AltroParams params;
  params.speed_bound = false;
  const Box box{Vec3(-1, -0.3, 0), Vec3(4, 0.3, 5)};
  const AltroProblem p = straightProblem(params, Vec3(0, 0, 1), Vec3(2, 0, 4), 2.5, box, weak,
                                         Vec3(0, 1.0, 0));
  AlIlqrSolver s(p);
  const SolveReport r = solve(p, &s);
  ASSERT_TRUE(r.converged) << r.message;
  double y_max = -INFINITY, u_max = 0.0;
  for (const auto& x : s.states()) y_max = std::max(y_max, x(kP + 1));
  for (const auto& u : s.inputs()) u_max = std::max(u_max, u.maxCoeff());
  const double y_bound = 0.3 - params.corridor_margin;
  EXPECT_LE(y_max, y_bound + params.constraint_tol);
  EXPECT_GT(y_max, y_bound - 1e-3) << "corridor face not active";
  EXPECT_LE(u_max, weak.maxRotorThrust() + params.constraint_tol);
  EXPECT_GT(u_max, weak.maxRotorThrust() - 1e-3) << "thrust bound not active";
}

TEST(AltroSolver, InfeasibleProblemFailsWithoutNaN) {
  // Terminal box 2 m outside the corridor: the AL loop cannot meet the tolerance.
  AltroParams params;
  params.max_outer_iterations = 6;
  const Box box{Vec3(-1, -1, 0), Vec3(2, 1, 2)};
  const AltroProblem p = straightProblem(params, Vec3(0, 0, 1), Vec3(4, 0, 1), 3.0, box);
  AlIlqrSolver s(p);
  const SolveReport r = solve(p, &s);
  EXPECT_FALSE(r.converged);
  EXPECT_FALSE(r.message.empty());
  EXPECT_TRUE(std::isfinite(r.cost));
  EXPECT_TRUE(std::isfinite(r.violation));
  EXPECT_GT(r.violation, 0.5);
  for (const auto& x : s.states()) EXPECT_TRUE(x.allFinite());
}

TEST(AltroProblem, StructuredAlExpansionMatchesDenseJacobians) {
  AltroParams params;
  const Box box{Vec3(-1, -1, 0), Vec3(4, 1, 2)};
  const AltroProblem p = straightProblem(params, Vec3(0, 0, 1), Vec3(3, 0, 1), 2.0, box);
  Rng rng(9);
  for (int k : {0, 1, p.N() / 2, p.N()}) {
    StateVec x = randomState(rng);
    x.segment<3>(kP) *= 3.0;  // some faces violated, some not
    const InputVec u = randomInput(rng);
    const int m = p.numConstraints(k);
    Eigen::VectorXd lambda(m), mu(m), c(m), c2(m);
    for (int i = 0; i < m; ++i) {
      lambda(i) = rng.uniform(0.0, 2.0) * (i % 3 == 0);
      mu(i) = rng.uniform(1.0, 10.0);
    }
    StateVec gx = StateVec::Zero();
    InputVec gu = InputVec::Zero();
    MatXX Hxx = MatXX::Zero();
    MatUU Huu = MatUU::Zero();
    p.addAlExpansion(k, x, u, lambda, mu, &c, &gx, &gu, &Hxx, &Huu);
    Eigen::MatrixXd Jx(m, kNx), Ju(m, kNu);
    p.constraints(k, x, u, &c2, &Jx, &Ju);
    EXPECT_LT((c - c2).cwiseAbs().maxCoeff(), 1e-15);
    Eigen::VectorXd y(m), h(m);
    for (int i = 0; i < m; ++i) {
      const double yb = lambda(i) + mu(i) * c(i);
      const bool eq = i < p.numEqualities(k);
      y(i) = eq ? yb : std::max(0.0, yb);
      h(i) = eq || yb > 0.0 ? mu(i) : 0.0;
    }
    EXPECT_LT((gx - Jx.transpose() * y).cwiseAbs().maxCoeff(), 1e-9) << k;
    EXPECT_LT((gu - Ju.transpose() * y).cwiseAbs().maxCoeff(), 1e-9) << k;
    EXPECT_LT((Hxx - Jx.transpose() * h.asDiagonal() * Jx).cwiseAbs().maxCoeff(), 1e-9) << k;
    EXPECT_LT((Huu - Ju.transpose() * h.asDiagonal() * Ju).cwiseAbs().maxCoeff(), 1e-9) << k;
    EXPECT_LT((Ju.transpose() * h.asDiagonal() * Jx).cwiseAbs().maxCoeff(), 1e-15)
        << "no state-input cross term";
  }
}

TEST(AltroSolver, PolishReachesOneMicroWithFewerOuterIterations) {
  // The sideways bulge against a corridor face (active rows): with the polish the solve ends
  // at violation <= 1e-6 after projection steps; without it the AL loop alone needs more
  // outer iterations for the same tolerance.
  AltroParams params;
  ASSERT_TRUE(params.polish);
  ASSERT_LE(params.constraint_tol, 1e-6);
  const Box narrow{Vec3(-1, -0.3, 0), Vec3(4, 0.3, 2)};
  const AltroProblem p = straightProblem(params, Vec3(0, 0, 1), Vec3(3, 0, 1.5), 2.5, narrow,
                                         VehicleModel(), Vec3(0, 0.8, 0));
  AlIlqrSolver s(p);
  const SolveReport r = solve(p, &s);
  ASSERT_TRUE(r.converged) << r.message;
  EXPECT_TRUE(r.polished);
  EXPECT_GE(r.polish_iterations, 1);
  EXPECT_LE(p.maxViolation(s.states(), s.inputs()), 1e-6);
  double y_max = -INFINITY;
  for (const auto& x : s.states()) y_max = std::max(y_max, x(kP + 1));
  EXPECT_GT(y_max, 0.3 - params.corridor_margin - 1e-3) << "corridor face not active";
  for (int k = 0; k < p.N(); ++k)
    EXPECT_LT((p.model().step(s.states()[k], s.inputs()[k], p.dt()) - s.states()[k + 1])
                  .cwiseAbs()
                  .maxCoeff(),
              1e-12);
  AltroParams plain = params;
  plain.polish = false;
  plain.max_outer_iterations = 30;
  const AltroProblem q = straightProblem(plain, Vec3(0, 0, 1), Vec3(3, 0, 1.5), 2.5, narrow,
                                         VehicleModel(), Vec3(0, 0.8, 0));
  AlIlqrSolver s2(q);
  const SolveReport r2 = solve(q, &s2);
  EXPECT_FALSE(r2.polished);
  if (r2.converged) {
    EXPECT_GT(r2.outer_iterations, r.outer_iterations);
  }
  // Both solve the same problem: the polished cost is within 1 % of the AL-only one.
  if (r2.converged) {
    EXPECT_LE(std::abs(r.cost - r2.cost), 0.01 * r2.cost);
  }
}

TEST(AltroSolver, TrackingInitialGuessFollowsTheReference) {
  AltroParams params;
  // One inner tolerance for both guesses (the hover guess starts above intermediate_violation
  // and would otherwise get the looser cost_tol_intermediate in its first outer iteration).
  params.cost_tol_intermediate = params.cost_tol;
  // A long, slow reference like the front-ends' (15 m in 15 s, 150 knots).
  const Box box{Vec3(-1, -1, 0), Vec3(16, 1, 2)};
  const AltroProblem p = straightProblem(params, Vec3(0, 0, 1), Vec3(15, 0, 1), 15.0, box);
  const std::vector<InputVec> U = trackingInitialGuess(p);
  ASSERT_EQ(U.size(), static_cast<size_t>(p.N()));
  StateVec x = p.start();
  double err = 0.0;
  for (int k = 0; k < p.N(); ++k) {
    ASSERT_TRUE(U[k].allFinite());
    EXPECT_GE(U[k].minCoeff(), p.model().vehicle().minRotorThrust() - 1e-12);
    EXPECT_LE(U[k].maxCoeff(), p.model().vehicle().maxRotorThrust() + 1e-12);
    x = p.model().step(x, U[k], p.dt());
    err = std::max(err, (x.segment<3>(kP) - p.reference()[k + 1].segment<3>(kP)).norm());
  }
  EXPECT_LT(err, 0.5) << "the closed-loop rollout should follow the reference";
  // No more iLQR iterations than from hover inputs here (on the generated maps' bending
  // references it saves most of them: bench_altro with tracking_guess false / true).
  AlIlqrSolver a(p), b(p);
  const SolveReport ra = a.solve(U, StopCondition());
  const SolveReport rb = solve(p, &b);
  ASSERT_TRUE(ra.converged && rb.converged);
  EXPECT_LE(ra.iterations, rb.iterations);
  EXPECT_LE(std::abs(ra.cost - rb.cost), 0.01 * rb.cost);
}

namespace {
// An L-shaped timed polyline without velocities, like JPS's and RRT*'s references: (0, 0, 1)
// -> (6, 0, 1) -> (6, 6, 1) at 1.2 m/s, in two boxes whose time windows overlap at the corner.
BackEndInput timedPolylineInput() {
  BackEndInput in;
  in.start.pos = Vec3(0, 0, 1);
  in.goal.pos = Vec3(6, 6, 1);
  in.reference.positions = {Vec3(0, 0, 1), Vec3(6, 0, 1), Vec3(6, 6, 1)};
  in.reference.times = {0.0, 5.0, 10.0};
  in.corridor.polytopes.push_back(Polytope::fromBox({Vec3(-1, -1, 0), Vec3(7, 1, 2)}));
  in.corridor.polytopes.push_back(Polytope::fromBox({Vec3(5, -1, 0), Vec3(7, 7, 2)}));
  in.corridor.time_windows = {{0.0, 5.5}, {4.5, 10.0}};
  return in;
}
// Largest position gap between the rollout of the tracking guess and the reference.
double trackingGuessLag(const AltroProblem& p) {
  const std::vector<InputVec> U = trackingInitialGuess(p);
  StateVec x = p.start();
  double err = 0.0;
  for (int k = 0; k < p.N(); ++k) {
    x = p.model().step(x, U[k], p.dt());
    err = std::max(err, (x.segment<3>(kP) - p.reference()[k + 1].segment<3>(kP)).norm());
  }
  return err;
}
}  // namespace

TEST(AltroProblem, TimedPolylineGetsSmoothedVelocities) {
  const BackEndInput in = timedPolylineInput();
  AltroParams params;
  AltroProblem p;
  ASSERT_EQ(p.setup(in, params), "");
  ASSERT_EQ(p.N(), 100);
  const auto vel = [&](int k) { return Vec3(p.reference()[k].segment<3>(kV)); };
  // The segments' velocities away from the corner, at rest at both ends.
  EXPECT_LT((vel(25) - Vec3(1.2, 0, 0)).norm(), 1e-9);
  EXPECT_LT((vel(75) - Vec3(0, 1.2, 0)).norm(), 1e-9);
  EXPECT_LT(vel(0).norm(), 1e-12);
  EXPECT_LT(vel(p.N()).norm(), 1e-12);
  // The corner's velocity jump (1.2 sqrt 2 m/s) spread over the 0.4 s window: at most a fifth
  // of it per knot (central differences alone: half of it).
  double step = 0.0;
  for (int k = 40; k < 60; ++k) step = std::max(step, (vel(k + 1) - vel(k)).norm());
  EXPECT_LT(step, 0.21 * 1.2 * std::sqrt(2.0));
  // The tracking guess follows the reference; without the derived velocities (smoothing 0, as
  // before) the reference is at rest along the path and the guess lags behind it by metres.
  // (The largest gap is at the corner, which the closed loop cuts by about half a metre.)
  const double lag = trackingGuessLag(p);
  EXPECT_LT(lag, 0.6);
  params.reference_velocity_smoothing = 0.0;
  AltroProblem p0;
  ASSERT_EQ(p0.setup(in, params), "");
  for (const StateVec& x : p0.reference()) EXPECT_EQ(x.segment<3>(kV).norm(), 0.0);
  EXPECT_GT(trackingGuessLag(p0), 3.0 * lag);
  // The back-end plans it (every constraint met, post-check passed).
  AltroBackEnd be;
  const auto r = be.optimize(in, StopCondition());
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_LE(r.stats.at("violation"), be.params().constraint_tol);
}

TEST(AltroSolver, ExtrapolatedStopSavesFirstOuterIterations) {
  // The timed polyline above: its first outer iteration converges fast enough that the
  // extrapolated next decrease is below cost_tol one iteration before the actual one is.
  AltroParams params;
  AltroProblem p;
  ASSERT_EQ(p.setup(timedPolylineInput(), params), "");
  params.extrapolated_stop_first_outer = false;
  AltroProblem p_off;
  ASSERT_EQ(p_off.setup(timedPolylineInput(), params), "");
  AlIlqrSolver a(p), b(p_off);
  const SolveReport ra = a.solve(trackingInitialGuess(p), StopCondition());
  const SolveReport rb = b.solve(trackingInitialGuess(p_off), StopCondition());
  ASSERT_TRUE(ra.converged && rb.converged);
  EXPECT_LT(ra.iterations, rb.iterations);
  EXPECT_LE(ra.violation, params.constraint_tol);
  EXPECT_LE(std::abs(ra.cost - rb.cost), 1e-3 * rb.cost);
}

TEST(AltroBackEnd, ReferenceEndingMovingIsBroughtToRestInTheGoalRegion) {
  // A timed reference that arrives at the goal at 1.5 m/s (like SST's): the back-end appends
  // knots, stops at the goal and its post-check accepts the at-rest end.
  AltroBackEnd be;
  BackEndInput in;
  in.start.pos = Vec3(0, 0, 1);
  in.goal.pos = Vec3(4, 0, 1);
  in.goal.vel = Vec3(1.5, 0, 0);
  in.corridor.polytopes.push_back(Polytope::fromBox({Vec3(-1, -1, 0), Vec3(6, 1, 2)}));
  in.corridor.time_windows.emplace_back(0.0, 4.0);
  for (int i = 0; i <= 8; ++i) {
    const double t = 0.5 * i, s = t / 4.0;
    in.reference.times.push_back(t);
    in.reference.positions.push_back(Vec3(0, 0, 1) + Vec3(4 * s * s, 0, 0));
    in.reference.velocities.push_back(Vec3(2 * s, 0, 0) * 0.75 / 1.0);
  }
  in.reference.velocities.back() = in.goal.vel;
  const auto r = be.optimize(in, StopCondition());
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_GT(r.value.duration(), 4.0 + 1.0);
  EXPECT_LT(r.value.evaluate(r.value.duration(), 1).norm(), 1e-3);
  EXPECT_LT((r.value.evaluate(r.value.duration()) - in.goal.pos).cwiseAbs().maxCoeff(),
            be.params().goal_tolerance + 1e-6);
  EXPECT_LE(r.stats.at("violation"), be.params().constraint_tol);
  // The pipeline's validation compares with the reference's moving end state: an at-rest end
  // is accepted there too (shared checkTrajectory).
  CheckTarget target;
  target.start = in.start;
  target.goal = in.goal;  // moving at 1.5 m/s
  target.corridor = &in.corridor;
  EXPECT_TRUE(checkTrajectory(r.value, target, be.checkLimits(in), be.params().check).ok);
  target.goal.vel = Vec3(0, 0, 0);
  EXPECT_TRUE(checkTrajectory(r.value, target, be.checkLimits(in), be.params().check).ok);
}

namespace {
// Largest gap between the body rate the interpolated position curve implies (flatness, as the
// post-check reads it) and the knots' body rate (linear between knots), over the trajectory.
double flatnessBodyRateGap(const Trajectory& traj, const VehicleModel& vehicle) {
  FlatnessMap flat(vehicle);
  double gap = 0.0;
  for (double t = 0.0; t <= traj.duration(); t += 1e-3) {
    const TrajectorySample s = traj.sample(t);
    const FlatState fs = flat.forward(s.vel, s.acc, s.jerk);
    gap = std::max(gap, std::abs(fs.body_rate.norm() - s.body_rate->norm()));
  }
  return gap;
}
}  // namespace

TEST(AltroBackEnd, InterpolatedBodyRateFollowsTheKnotsWhenTheThrustJumps) {
  // Held thrust that alternates by +-25 % of the weight each knot while a roll torque turns
  // the vehicle: the true acceleration jumps at every knot along the (rotating) thrust axis.
  // The knot form's one acceleration per knot is the mean of the two sides; taking one side
  // puts the jump into the neighbouring piece's jerk, which the post-check's flatness map
  // reads as body rate.
  AltroParams params;
  const VehicleModel vehicle;
  const Box box{Vec3(-5, -5, -5), Vec3(5, 5, 5)};
  const AltroProblem p = straightProblem(params, Vec3(0, 0, 0), Vec3(1, 0, 0), 2.0, box);
  const QuadModel& model = p.model();
  const Eigen::Matrix4d alloc_inv = rotorGeometry(vehicle).allocation_inverse;
  std::vector<StateVec> X(p.N() + 1);
  std::vector<InputVec> U(p.N());
  X[0] = p.start();
  for (int k = 0; k < p.N(); ++k) {
    Eigen::Vector4d wrench;
    wrench << vehicle.weight() * (1.0 + 0.25 * (k % 2 ? 1 : -1)),
        0.02 * std::sin(0.4 * k), 0.0, 0.0;
    U[k] = alloc_inv * wrench;
    X[k + 1] = model.step(X[k], U[k], p.dt());
  }
  const auto traj = knotTrajectory(p, X, U);
  ASSERT_TRUE(traj.ok()) << traj.message;
  // The same knots with the one-sided acceleration (the input applied from each knot on).
  KnotSequence one_sided = *traj.value.knots();
  for (int k = 0; k <= p.N(); ++k)
    one_sided.accelerations[k] = model.acceleration(X[k], U[std::min(k, p.N() - 1)]);
  const auto traj1 = Trajectory::fromKnots(one_sided);
  ASSERT_TRUE(traj1.ok());
  double w_max = 0.0;
  for (const auto& x : X) w_max = std::max(w_max, x.segment<3>(kW).norm());
  const double gap = flatnessBodyRateGap(traj.value, vehicle);
  const double gap1 = flatnessBodyRateGap(traj1.value, vehicle);
  // Measured: w_max 1.48 rad/s, gap 0.73 (mean) vs 2.94 rad/s (one-sided).
  EXPECT_LT(gap, 0.5 * gap1);
  EXPECT_LT(gap, 0.6 * w_max);
}

TEST(AltroBackEnd, StatusesOfBadInput) {
  AltroBackEnd be;
  BackEndInput in;
  in.start.pos = Vec3(0, 0, 1);
  in.goal.pos = Vec3(3, 0, 1);
  in.corridor.polytopes.push_back(Polytope::fromBox({Vec3(-1, -1, 0), Vec3(4, 1, 2)}));
  in.corridor.time_windows.emplace_back(0.0, 3.0);
  in.reference.positions = {in.start.pos, in.goal.pos};  // untimed
  EXPECT_EQ(be.optimize(in, StopCondition()).status, Status::kInvalidInput);
  in.reference.times = {0.0, 3.0};
  in.vehicle.drag_coefficient = Vec3(0.1, 0.1, 0.1);
  EXPECT_EQ(be.optimize(in, StopCondition()).status, Status::kInvalidInput);
  in.vehicle.drag_coefficient.setZero();
  in.corridor.time_windows.clear();
  EXPECT_EQ(be.optimize(in, StopCondition()).status, Status::kInvalidInput);
  in.corridor.time_windows.emplace_back(0.0, 3.0);
  in.goal.pos = Vec3(9, 0, 1);
  EXPECT_EQ(be.optimize(in, StopCondition()).status, Status::kInfeasible);
  EXPECT_NE(be.configure("dt: -1"), "");
  EXPECT_NE(be.configure("penalty_scaling: 0.5"), "");
  EXPECT_EQ(be.configure("dt: 0.1\nspeed_bound: false"), "");
  EXPECT_FALSE(be.params().speed_bound);
}

TEST(AltroIpopt, SmallProblemsCostWithinOnePercentOfIpopt) {
  // Two small problems (N = 20-25): a straight flight and the sideways bulge with an active
  // corridor face. Ipopt starts from the reference (not from the AL-iLQR solution).
  AltroParams params;
  params.constraint_tol = 1e-6;
  params.max_outer_iterations = 20;
  const Box wide{Vec3(-1, -1, 0), Vec3(4, 1, 2)};
  const Box narrow{Vec3(-1, -0.3, 0), Vec3(4, 0.3, 2)};
  const AltroProblem problems[] = {
      straightProblem(params, Vec3(0, 0, 1), Vec3(3, 0, 1), 2.0, wide),
      straightProblem(params, Vec3(0, 0, 1), Vec3(3, 0, 1.5), 2.5, narrow, VehicleModel(),
                      Vec3(0, 0.8, 0))};
  for (const AltroProblem& p : problems) {
    AlIlqrSolver s(p);
    const SolveReport r = solve(p, &s);
    ASSERT_TRUE(r.converged) << r.message;
    const IpoptReport ip = solveWithIpopt(p);
    ASSERT_TRUE(ip.solved) << "ipopt status " << ip.status;
    EXPECT_LE(ip.violation, 1e-6);
    EXPECT_LE(std::abs(r.cost - ip.cost), 0.01 * ip.cost)
        << "altro " << r.cost << " ipopt " << ip.cost;
    // The polish takes the AL-iLQR result to constraint_tol (1e-6); Ipopt to its own tol.
    EXPECT_LE(r.violation, std::max(ip.violation, params.constraint_tol));
  }
}

TEST(AltroEndToEnd, FrontEndCorridorAltroOnGeneratedMapsVerifiedIndependently) {
  // Front-end and corridor budgets raised: this tests the back-end, and on a loaded machine
  // the 0.2 s front-end budget drops episodes before it.
  PipelineConfig cfg;
  cfg.pipeline.frontend_timeout = 5.0;
  cfg.pipeline.corridor_timeout = 5.0;
  int successes = 0, runs = 0;
  for (const char* type : {"maze", "obstacles"})
    for (const char* fe : {"jps", "rrt_star"})
      for (uint64_t seed : {1, 2}) {
        GeneratedMap gm;
        const PlanningMap pm = testing_util::planningMapOfGenerated(type, seed, cfg, &gm);
        EpisodeRequest req;
        req.start.pos = gm.start.pos;
        req.goal.pos = gm.goal.pos;
        req.frontend = fe;
        req.backend = "altro";
        req.seed = seed;
        const EpisodeResult e = runEpisode(pm, req, cfg);
        if (e.stages.count("backend") == 0) continue;  // front-end or corridor failed
        ++runs;
        if (!e.success()) continue;
        ++successes;
        // Every success: the pipeline's check and verify passed, and an own sampler against
        // the raw map (vehicle sphere), the speed limit and the goal.
        ASSERT_TRUE(e.check && e.check->ok) << type << seed << fe;
        ASSERT_TRUE(e.verify && e.verify->ok) << type << seed << fe;
        ASSERT_NE(e.trajectory.knots(), nullptr);
        const SphereCollisionChecker sphere(*pm.raw, cfg.vehicle.radius);
        const double T = e.trajectory.duration();
        for (double t = 0.0; t <= T; t += 5e-3) {
          const Vec3 p = e.trajectory.evaluate(t);
          ASSERT_TRUE(p.allFinite());
          ASSERT_FALSE(sphere.collides(p)) << type << seed << fe << " t = " << t;
          ASSERT_LE(e.trajectory.evaluate(t, 1).norm(), cfg.pipeline.limits.v_max * 1.05);
        }
        EXPECT_LE((e.trajectory.evaluate(T) - gm.goal.pos).norm(),
                  cfg.pipeline.goal_tolerance + 1e-9);
        EXPECT_LT(e.trajectory.evaluate(T, 1).norm(), 0.1);
      }
  ASSERT_GE(runs, 4);
  EXPECT_GE(successes, (3 * runs) / 4) << successes << " of " << runs;
}
