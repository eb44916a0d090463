#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "quadplan/backend/gcopter/minco.h"
#include "quadplan/core/rng.h"

using namespace quadplan;
using namespace quadplan::gcopter;

namespace {

struct Case {
  Eigen::Matrix3d head, tail;
  Eigen::Matrix3Xd q;
  Eigen::VectorXd T;
};

Case randomCase(Rng& rng, int n, bool rest) {
  Case c;
  for (int k = 0; k < 3; ++k) {
    for (int d = 0; d < 3; ++d) {
      c.head(k, d) = (d == 0 || !rest) ? rng.uniform(-2, 2) : 0.0;
      c.tail(k, d) = (d == 0 || !rest) ? rng.uniform(-2, 2) : 0.0;
    }
  }
  c.q.resize(3, n - 1);
  for (int i = 0; i < n - 1; ++i)
    c.q.col(i) = Vec3(rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-5, 5));
  c.T.resize(n);
  for (int i = 0; i < n; ++i) c.T(i) = rng.uniform(0.5, 3.0);
  return c;
}

}  // namespace

TEST(BandedSystem, MatchesDenseSolve) {
  Rng rng(3);
  const int n = 30, lo = 4, up = 6;
  BandedSystem b;
  b.resize(n, lo, up);
  Eigen::MatrixXd dense = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = std::max(0, i - lo); j <= std::min(n - 1, i + up); ++j) {
      const double v = rng.uniform(-1, 1) + (i == j ? 10.0 : 0.0);
      b(i, j) = v;
      dense(i, j) = v;
    }
  Eigen::MatrixX3d rhs = Eigen::MatrixX3d::Random(n, 3);
  ASSERT_TRUE(b.factorize());
  Eigen::MatrixX3d x = rhs, xt = rhs;
  b.solve(&x);
  b.solveTranspose(&xt);
  EXPECT_LT((dense * x - rhs).norm(), 1e-12);
  EXPECT_LT((dense.transpose() * xt - rhs).norm(), 1e-12);
  BandedSystem singular;
  singular.resize(3, 1, 1);
  EXPECT_FALSE(singular.factorize());
}

// One piece, rest to rest: the minimum-jerk quintic p0 + (p1 - p0)(10 s^3 - 15 s^4 + 6 s^5).
TEST(Minco, OnePieceRestToRestClosedForm) {
  const Vec3 p0(1, -2, 0.5), p1(4, 3, 2.5);
  const double T = 2.5;
  Eigen::Matrix3d head = Eigen::Matrix3d::Zero(), tail = Eigen::Matrix3d::Zero();
  head.col(0) = p0;
  tail.col(0) = p1;
  MincoS3 m;
  m.reset(head, tail, 1);
  Eigen::VectorXd Tv(1);
  Tv << T;
  ASSERT_TRUE(m.generate(Eigen::Matrix3Xd(3, 0), Tv));
  const Trajectory traj = m.toTrajectory();
  for (int k = 0; k <= 20; ++k) {
    const double t = T * k / 20.0, s = t / T;
    const Vec3 expect =
        p0 + (p1 - p0) * (10 * std::pow(s, 3) - 15 * std::pow(s, 4) + 6 * std::pow(s, 5));
    EXPECT_NEAR((traj.evaluate(t) - expect).norm(), 0.0, 1e-12);
  }
  // Jerk integral of the closed form: 720 |p1 - p0|^2 / T^5.
  EXPECT_NEAR(m.energy(), 720.0 * (p1 - p0).squaredNorm() / std::pow(T, 5), 1e-9);
  EXPECT_NEAR(traj.integralSquaredDerivative(3), m.energy(), 1e-9);
}

TEST(Minco, BoundaryConditionsWaypointsAndC4Continuity) {
  Rng rng(5);
  for (int n : {1, 2, 5, 20}) {
    const Case c = randomCase(rng, n, false);
    MincoS3 m;
    m.reset(c.head, c.tail, n);
    ASSERT_TRUE(m.generate(c.q, c.T));
    const Trajectory traj = m.toTrajectory();
    ASSERT_EQ(traj.numPieces(), static_cast<size_t>(n));
    for (int d = 0; d < 3; ++d) {
      EXPECT_NEAR((traj.evaluate(0.0, d) - c.head.col(d)).norm(), 0.0, 1e-9) << "n " << n;
      EXPECT_NEAR((traj.evaluate(traj.duration(), d) - c.tail.col(d)).norm(), 0.0, 1e-8);
    }
    for (int i = 0; i + 1 < n; ++i) {
      const Trajectory left({c.T(i)}, {traj.coeffs()[i]});
      const Trajectory right({c.T(i + 1)}, {traj.coeffs()[i + 1]});
      EXPECT_NEAR((left.evaluate(c.T(i)) - c.q.col(i)).norm(), 0.0, 1e-9);
      for (int d = 0; d <= 4; ++d) {
        const double scale = 1.0 + left.evaluate(c.T(i), d).norm();
        EXPECT_NEAR((left.evaluate(c.T(i), d) - right.evaluate(0.0, d)).norm(), 0.0, 1e-9 * scale)
            << "n " << n << " knot " << i << " derivative " << d;
      }
    }
    EXPECT_NEAR(traj.integralSquaredDerivative(3), m.energy(), 1e-8 * (1.0 + m.energy()));
  }
}

// Energy and a random linear cost in the coefficients, pushed through the adjoint, against
// central differences of generate() in every waypoint coordinate and duration.
TEST(Minco, AdjointGradientMatchesFiniteDifferences) {
  Rng rng(9);
  for (int n : {1, 3, 8}) {
    const Case c = randomCase(rng, n, false);
    const Eigen::MatrixX3d W = Eigen::MatrixX3d::Random(6 * n, 3);
    auto cost = [&](const Eigen::Matrix3Xd& q, const Eigen::VectorXd& T, bool with_energy) {
      MincoS3 m;
      m.reset(c.head, c.tail, n);
      EXPECT_TRUE(m.generate(q, T));
      return (with_energy ? m.energy() : 0.0) + (W.array() * m.coeffs().array()).sum() +
             0.5 * T.squaredNorm();
    };
    for (bool with_energy : {true, false}) {
      MincoS3 m;
      m.reset(c.head, c.tail, n);
      ASSERT_TRUE(m.generate(c.q, c.T));
      Eigen::MatrixX3d gc = W;
      Eigen::VectorXd gt = c.T;  // d(0.5 |T|^2)/dT
      if (with_energy) m.addEnergyGradient(&gc, &gt);
      Eigen::Matrix3Xd gq;
      Eigen::VectorXd gT;
      m.propagateGradient(gc, gt, &gq, &gT);
      const double h = 1e-6;
      // Central differences lose about eps |cost| / h to rounding.
      const double round = 1e-15 * std::abs(cost(c.q, c.T, with_energy)) / h;
      for (int i = 0; i + 1 < n; ++i)
        for (int k = 0; k < 3; ++k) {
          Eigen::Matrix3Xd qp = c.q, qm = c.q;
          qp(k, i) += h;
          qm(k, i) -= h;
          const double fd = (cost(qp, c.T, with_energy) - cost(qm, c.T, with_energy)) / (2 * h);
          EXPECT_NEAR(gq(k, i), fd, 1e-6 * (1.0 + std::abs(fd)) + round) << "n " << n << " q " << i;
        }
      for (int i = 0; i < n; ++i) {
        Eigen::VectorXd Tp = c.T, Tm = c.T;
        Tp(i) += h;
        Tm(i) -= h;
        const double fd = (cost(c.q, Tp, with_energy) - cost(c.q, Tm, with_energy)) / (2 * h);
        EXPECT_NEAR(gT(i), fd, 1e-6 * (1.0 + std::abs(fd)) + round) << "n " << n << " T " << i;
      }
    }
  }
}

// The partial energy gradient with respect to coefficients is exact (energy is quadratic).
TEST(Minco, EnergyPartialGradient) {
  Rng rng(13);
  const Case c = randomCase(rng, 4, false);
  MincoS3 m;
  m.reset(c.head, c.tail, 4);
  ASSERT_TRUE(m.generate(c.q, c.T));
  Eigen::MatrixX3d gc = Eigen::MatrixX3d::Zero(24, 3);
  Eigen::VectorXd gt = Eigen::VectorXd::Zero(4);
  m.addEnergyGradient(&gc, &gt);
  // Directional check through Trajectory::integralSquaredDerivative on perturbed coeffs.
  const Eigen::MatrixX3d dir = Eigen::MatrixX3d::Random(24, 3);
  auto energyOf = [&](const Eigen::MatrixX3d& coeffs, const Eigen::VectorXd& T) {
    std::vector<double> d(4);
    std::vector<Trajectory::Coeffs> cs(4);
    for (int i = 0; i < 4; ++i) {
      d[i] = T(i);
      cs[i] = coeffs.middleRows<6>(6 * i).transpose();
    }
    return Trajectory(d, cs).integralSquaredDerivative(3);
  };
  const double h = 1e-6;
  const double fd =
      (energyOf(m.coeffs() + h * dir, c.T) - energyOf(m.coeffs() - h * dir, c.T)) / (2 * h);
  EXPECT_NEAR((gc.array() * dir.array()).sum(), fd, 1e-6 * (1 + std::abs(fd)));
  for (int i = 0; i < 4; ++i) {
    Eigen::VectorXd Tp = c.T, Tm = c.T;
    Tp(i) += h;
    Tm(i) -= h;
    const double fdt = (energyOf(m.coeffs(), Tp) - energyOf(m.coeffs(), Tm)) / (2 * h);
    EXPECT_NEAR(gt(i), fdt, 1e-6 * (1 + std::abs(fdt)));
  }
}

TEST(Minco, ZeroDurationFailsCleanly) {
  Rng rng(1);
  Case c = randomCase(rng, 3, true);
  c.T(1) = 0.0;
  MincoS3 m;
  m.reset(c.head, c.tail, 3);
  EXPECT_FALSE(m.generate(c.q, c.T));
}
