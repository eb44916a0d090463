// Finite-difference checks of every GCOPTER gradient: each penalty alone (partials w.r.t.
// coefficients and durations), then the full unconstrained cost w.r.t. (tau, xi), and the
// shortest-path objective of the initial guess.
#include <gtest/gtest.h>

#include <cmath>

#include "quadplan/backend/gcopter/penalty.h"
#include "quadplan/backend/gcopter/problem.h"
#include "quadplan/backend/gcopter/synthetic_corridors.h"
#include "quadplan/core/rng.h"

using namespace quadplan;
using namespace quadplan::gcopter;

TEST(GcopterPenalty, SmoothedL1IsC2) {
  const double mu = 1e-2;
  double g = 0;
  EXPECT_EQ(smoothedL1(-1.0, mu, &g), 0.0);
  EXPECT_EQ(g, 0.0);
  EXPECT_NEAR(smoothedL1(mu, mu, &g), 0.5 * mu, 1e-15);
  EXPECT_NEAR(g, 1.0, 1e-12);
  EXPECT_NEAR(smoothedL1(2.0, mu, &g), 2.0 - 0.5 * mu, 1e-15);
  const double h = 1e-7;
  for (double x : {1e-3, 5e-3, 9.9e-3, 0.5}) {
    double g1, g2, g3;
    const double fd = (smoothedL1(x + h, mu, &g2) - smoothedL1(x - h, mu, &g3)) / (2 * h);
    smoothedL1(x, mu, &g1);
    EXPECT_NEAR(g1, fd, 1e-6);
  }
  // Second derivative continuous at 0 and mu: slope of the derivative tends to 0 at both.
  double a, b;
  smoothedL1(1e-6, mu, &a);
  smoothedL1(mu - 1e-6, mu, &b);
  EXPECT_LT(a, 1e-6);
  EXPECT_GT(b, 1.0 - 1e-6);
}

namespace {

struct PieceCase {
  Eigen::MatrixX3d c;
  Eigen::VectorXd T;
  std::vector<Polytope> polys;
};

// Two random quintic pieces with large derivatives in a small box, so every constraint is
// violated somewhere.
PieceCase violatingCase(Rng& rng) {
  PieceCase pc;
  pc.c = Eigen::MatrixX3d::Zero(12, 3);
  for (int r = 0; r < 12; ++r)
    for (int k = 0; k < 3; ++k) pc.c(r, k) = rng.uniform(-3.0, 3.0);
  pc.T.resize(2);
  pc.T << 1.3, 0.9;
  Polytope box = Polytope::fromBox({Vec3(-1, -1, -1), Vec3(1, 1, 1)});
  box.addHalfspace(Vec3(1, 1, 0), 0.5);
  pc.polys = {box, Polytope::fromBox({Vec3(-2, -0.5, -1), Vec3(0.5, 2, 3)})};
  return pc;
}

void checkPenaltyGradient(const PenaltySetup& s, const PieceCase& pc, const char* what) {
  Eigen::MatrixX3d gc = Eigen::MatrixX3d::Zero(12, 3);
  Eigen::VectorXd gt = Eigen::VectorXd::Zero(2);
  PenaltyTerms terms;
  const double f0 = addSampledPenalties(s, pc.polys, pc.c, pc.T, &gc, &gt, &terms);
  EXPECT_GT(f0, 0.0) << what << " penalty not active";
  EXPECT_NEAR(terms.total(), f0, 1e-9 * f0);
  auto f = [&](const Eigen::MatrixX3d& c, const Eigen::VectorXd& T) {
    Eigen::MatrixX3d a = Eigen::MatrixX3d::Zero(12, 3);
    Eigen::VectorXd b = Eigen::VectorXd::Zero(2);
    return addSampledPenalties(s, pc.polys, c, T, &a, &b);
  };
  const double h = 1e-7;
  for (int r = 0; r < 12; ++r)
    for (int k = 0; k < 3; ++k) {
      Eigen::MatrixX3d cp = pc.c, cm = pc.c;
      cp(r, k) += h;
      cm(r, k) -= h;
      const double fd = (f(cp, pc.T) - f(cm, pc.T)) / (2 * h);
      EXPECT_NEAR(gc(r, k), fd, 2e-5 * (1.0 + std::abs(fd)))
          << what << " c(" << r << "," << k << ")";
    }
  for (int i = 0; i < 2; ++i) {
    Eigen::VectorXd Tp = pc.T, Tm = pc.T;
    Tp(i) += h;
    Tm(i) -= h;
    const double fd = (f(pc.c, Tp) - f(pc.c, Tm)) / (2 * h);
    EXPECT_NEAR(gt(i), fd, 2e-5 * (1.0 + std::abs(fd))) << what << " T" << i;
  }
}

PenaltySetup only(const char* which) {
  PenaltySetup s;
  s.w_corridor = s.w_speed = s.w_thrust = s.w_body_rate = s.w_tilt = 0.0;
  const std::string w(which);
  // Unit weights keep finite differences well scaled; limits low enough to be violated.
  if (w == "corridor") s.w_corridor = 1.0;
  if (w == "speed") s.w_speed = 1.0;
  if (w == "thrust_max") s.w_thrust = 1.0, s.thrust_max = 20.0;
  if (w == "thrust_min") s.w_thrust = 1.0, s.thrust_min = 30.0, s.thrust_max = 1e3;
  if (w == "body_rate") s.w_body_rate = 1.0, s.body_rate_max = 0.3;
  if (w == "tilt") s.w_tilt = 1.0, s.tilt_max = 0.4;
  // Exercise the drag terms of the flatness backward pass.
  s.vehicle.drag_coefficient = Vec3(0.1, 0.1, 0.05);
  return s;
}

}  // namespace

TEST(GcopterPenalty, EachPenaltyGradientMatchesFiniteDifferences) {
  Rng rng(17);
  for (int trial = 0; trial < 4; ++trial) {
    const PieceCase pc = violatingCase(rng);
    for (const char* which :
         {"corridor", "speed", "thrust_max", "thrust_min", "body_rate", "tilt"}) {
      checkPenaltyGradient(only(which), pc, which);
    }
    checkPenaltyGradient(PenaltySetup(), pc, "all");
  }
}

namespace {

// Full problem on a maze corridor: FD of cost(x) along every coordinate.
void checkProblemGradient(GcopterParams params, uint64_t seed, const char* what) {
  Rng rng(seed);
  MazeCorridorSpec spec;
  spec.polytopes = 4;
  BackEndInput in = makeMazeCorridor(rng, spec);
  in.start.vel = Vec3(0.5, 0.1, 0.0);
  in.goal.acc = Vec3(0.0, 0.2, 0.1);
  GcopterProblem prob;
  ASSERT_TRUE(prob.setup(in, params).ok());
  if (std::isfinite(params.max_piece_length)) {
    EXPECT_GT(prob.pieces(), prob.polytopes()) << what;
  } else {
    EXPECT_EQ(prob.pieces(), prob.polytopes()) << what;
  }
  Eigen::VectorXd x = prob.initialGuess();
  for (int i = 0; i < x.size(); ++i) x(i) += rng.uniform(-0.3, 0.3);  // off the init path
  Eigen::VectorXd g(x.size()), tmp(x.size());
  const double f0 = prob.cost(x, &g);
  ASSERT_TRUE(std::isfinite(f0));
  const double h = 1e-6;
  for (int i = 0; i < x.size(); ++i) {
    Eigen::VectorXd xp = x, xm = x;
    xp(i) += h;
    xm(i) -= h;
    const double fd = (prob.cost(xp, &tmp) - prob.cost(xm, &tmp)) / (2 * h);
    EXPECT_NEAR(g(i), fd, 1e-5 * (1.0 + std::abs(fd))) << what << " variable " << i;
  }
}

}  // namespace

TEST(GcopterProblem, CostGradientMatchesFiniteDifferences) {
  GcopterParams p;
  // Energy only, time only, each penalty alone (unit weights), then the defaults.
  GcopterParams energy = p;
  energy.time_weight = 0;
  energy.weight_corridor = energy.weight_speed = energy.weight_thrust = 0;
  energy.weight_body_rate = energy.weight_tilt = 0;
  checkProblemGradient(energy, 1, "energy");
  GcopterParams time = energy;
  time.time_weight = 20;
  checkProblemGradient(time, 2, "time");
  const char* names[] = {"corridor", "speed", "thrust", "body_rate", "tilt"};
  for (int w = 0; w < 5; ++w) {
    GcopterParams one = energy;
    double* weights[] = {&one.weight_corridor, &one.weight_speed, &one.weight_thrust,
                         &one.weight_body_rate, &one.weight_tilt};
    *weights[w] = 1.0;
    one.max_tilt = 0.2;
    one.max_body_rate = 0.3;
    one.min_thrust = 20.0;  // above hover (14.7 N): the thrust penalty is active
    checkProblemGradient(one, 3 + w, names[w]);
  }
  checkProblemGradient(p, 10, "defaults");
  // Several pieces per polytope: waypoints parametrised inside the polytopes themselves.
  GcopterParams split = p;
  split.max_piece_length = 1.0;
  checkProblemGradient(split, 11, "split");
}

TEST(GcopterProblem, PieceSplittingFollowsThePathLength) {
  const BackEndInput in = makeBoxCorridor(
      {{Vec3(-0.5, -0.5, 0.5), Vec3(8.5, 0.5, 2.5)}, {Vec3(7.5, -0.5, 0.5), Vec3(8.5, 4.5, 2.5)}},
      Vec3(0, 0, 1), Vec3(8, 4, 1));
  GcopterParams p;
  GcopterProblem one;
  ASSERT_TRUE(one.setup(in, p).ok());
  EXPECT_EQ(one.pieces(), 2);
  p.max_piece_length = 2.0;
  GcopterProblem split;
  ASSERT_TRUE(split.setup(in, p).ok());
  // Shortest path: ~7.5 m to the corner square, then ~3.5 m: 1 + floor(L / 2) pieces each.
  EXPECT_EQ(split.pieces(), 4 + 2);
  EXPECT_EQ(split.piecePolytope(), (std::vector<int>{0, 0, 0, 0, 1, 1}));
  // The initial intra-polytope waypoints are spread along the path, not at the centroid.
  Eigen::Matrix3Xd q;
  Eigen::VectorXd T;
  Trajectory traj;
  ASSERT_TRUE(split.trajectory(split.initialGuess(), &traj));
  EXPECT_NEAR(traj.durations()[0], traj.durations()[1], 0.05);
}

TEST(GcopterProblem, PathLengthGradientMatchesFiniteDifferences) {
  Rng rng(31);
  MazeCorridorSpec spec;
  spec.polytopes = 5;
  const BackEndInput in = makeMazeCorridor(rng, spec);
  GcopterProblem prob;
  ASSERT_TRUE(prob.setup(in, GcopterParams()).ok());
  const int n = prob.pieces();
  Eigen::VectorXd xi(prob.numVariables() - n);
  for (int i = 0; i < xi.size(); ++i) xi(i) = rng.uniform(-1, 1);
  Eigen::VectorXd g, tmp;
  prob.pathLength(xi, &g);
  const double h = 1e-6;
  for (int i = 0; i < xi.size(); ++i) {
    Eigen::VectorXd xp = xi, xm = xi;
    xp(i) += h;
    xm(i) -= h;
    const double fd = (prob.pathLength(xp, &tmp) - prob.pathLength(xm, &tmp)) / (2 * h);
    EXPECT_NEAR(g(i), fd, 1e-6 * (1.0 + std::abs(fd)));
  }
}

// The penalty loop skips the flatness map where a bound proves thrust, tilt and body rate
// inside their limits; the terms must equal a direct evaluation at every sample, over
// trajectories and limits where some samples violate and others do not.
TEST(GcopterPenalty, FlatnessScreenKeepsEveryTerm) {
  Rng rng(23);
  int active = 0, quiet = 0;
  for (int trial = 0; trial < 200; ++trial) {
    PenaltySetup s;
    s.w_corridor = s.w_speed = 0.0;
    s.samples = 16;
    s.vehicle.drag_coefficient = Vec3(0.1, 0.1, 0.05);
    s.thrust_min = rng.uniform(0.0, 12.0);
    s.thrust_max = rng.uniform(13.0, 30.0);
    s.body_rate_max = rng.uniform(0.2, 3.0);
    s.tilt_max = rng.uniform(0.1, 1.2);
    Eigen::MatrixX3d c = Eigen::MatrixX3d::Zero(6, 3);
    const double scale = rng.uniform(0.05, 2.0);
    for (int r = 1; r < 6; ++r)
      for (int k = 0; k < 3; ++k) c(r, k) = scale * rng.uniform(-1.0, 1.0);
    Eigen::VectorXd T(1);
    T(0) = rng.uniform(0.5, 3.0);
    const std::vector<Polytope> polys{
        Polytope::fromBox({Vec3::Constant(-1e3), Vec3::Constant(1e3)})};
    Eigen::MatrixX3d gc = Eigen::MatrixX3d::Zero(6, 3);
    Eigen::VectorXd gt = Eigen::VectorXd::Zero(1);
    PenaltyTerms terms;
    addSampledPenalties(s, polys, c, T, &gc, &gt, &terms);

    FlatnessMap flat(s.vehicle);
    double thrust = 0.0, rate = 0.0, tilt = 0.0, d = 0.0;
    const double h = T(0) / s.samples;
    for (int j = 0; j <= s.samples; ++j) {
      const double t = j * h, wq = (j == 0 || j == s.samples ? 0.5 : 1.0) * h;
      const Eigen::Matrix<double, 6, 3> cc = c;
      const Vec3 v = (quinticBasis(t, 1) * cc).transpose();
      const Vec3 a = (quinticBasis(t, 2) * cc).transpose();
      const Vec3 jr = (quinticBasis(t, 3) * cc).transpose();
      const FlatState fs = flat.forward(v, a, jr);
      if (fs.thrust > s.thrust_max)
        thrust += wq * s.w_thrust * smoothedL1(fs.thrust - s.thrust_max, s.smoothing, &d);
      if (fs.thrust < s.thrust_min)
        thrust += wq * s.w_thrust * smoothedL1(s.thrust_min - fs.thrust, s.smoothing, &d);
      const double rv = fs.body_rate.squaredNorm() - s.body_rate_max * s.body_rate_max;
      if (rv > 0.0) rate += wq * s.w_body_rate * smoothedL1(rv, s.smoothing, &d);
      const double tv = std::cos(s.tilt_max) - fs.cosTilt();
      if (tv > 0.0) tilt += wq * s.w_tilt * smoothedL1(tv, s.smoothing, &d);
    }
    const double tol = 1e-9;
    EXPECT_NEAR(terms.thrust, thrust, tol * (1.0 + thrust)) << "trial " << trial;
    EXPECT_NEAR(terms.body_rate, rate, tol * (1.0 + rate)) << "trial " << trial;
    EXPECT_NEAR(terms.tilt, tilt, tol * (1.0 + tilt)) << "trial " << trial;
    (thrust + rate + tilt > 0.0 ? active : quiet) += 1;
  }
  // Both regimes occur, so the comparison covers skipped and evaluated samples.
  EXPECT_GT(active, 20);
  EXPECT_GT(quiet, 5);
}
