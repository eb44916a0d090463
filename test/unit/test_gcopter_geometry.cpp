#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>

#include "quadplan/backend/gcopter/geometry.h"
#include "quadplan/core/rng.h"

using namespace quadplan;
using namespace quadplan::gcopter;

namespace {

// Brute force: intersect every triple of planes, keep feasible points (O(m^4)).
std::vector<Vec3> bruteForceVertices(const Polytope& p) {
  std::vector<Vec3> out;
  const int m = p.numFaces();
  for (int i = 0; i < m; ++i)
    for (int j = i + 1; j < m; ++j)
      for (int k = j + 1; k < m; ++k) {
        Eigen::Matrix3d A;
        A << p.A.row(i), p.A.row(j), p.A.row(k);
        if (std::abs(A.determinant()) < 1e-9) continue;
        const Vec3 x = A.lu().solve(Vec3(p.b(i), p.b(j), p.b(k)));
        if (p.violation(x) > 1e-9) continue;
        bool dup = false;
        for (const Vec3& y : out) dup = dup || (x - y).norm() < 1e-7;
        if (!dup) out.push_back(x);
      }
  return out;
}

bool containsPoint(const Eigen::Matrix3Xd& V, const Vec3& x, double tol) {
  for (int i = 0; i < V.cols(); ++i)
    if ((V.col(i) - x).norm() < tol) return true;
  return false;
}

Polytope randomPolytope(Rng& rng, const Vec3& centre, int faces) {
  Polytope p = Polytope::fromBox({centre - Vec3::Constant(3), centre + Vec3::Constant(3)});
  for (int f = 0; f < faces; ++f) {
    Vec3 n(rng.normal(), rng.normal(), rng.normal());
    p.addHalfspace(n, n.normalized().dot(centre) * n.norm() + rng.uniform(0.3, 2.0) * n.norm());
  }
  return p;
}

// The line clipping enumerateVertices did before the hinted, row-contiguous loop (the faces
// in input order, Eigen dot products on the column-major rows): the new loop must find the
// same vertices, bit for bit and in the same order (GCOPTER's waypoint coordinates index them).
std::vector<Vec3> referenceLineClipping(const Polytope& p, double tol) {
  const int m = p.numFaces();
  std::vector<Vec3> verts;
  const double inf = std::numeric_limits<double>::infinity();
  for (int j = 0; j < m; ++j) {
    const Vec3 nj = p.A.row(j).transpose();
    for (int k = j + 1; k < m; ++k) {
      const Vec3 nk = p.A.row(k).transpose();
      const Vec3 d = nj.cross(nk);
      const double dn2 = d.squaredNorm();
      if (dn2 < 1e-18) continue;
      const Vec3 x0 = (p.b(j) * nk.cross(d) + p.b(k) * d.cross(nj)) / dn2;
      const Vec3 u = d / std::sqrt(dn2);
      double lo = -inf, hi = inf;
      bool empty = false;
      for (int l = 0; l < m && !empty; ++l) {
        if (l == j || l == k) continue;
        const double a = p.A.row(l).dot(u);
        const double c = p.b(l) - p.A.row(l).dot(x0);
        if (std::abs(a) < 1e-9) {
          if (c < -tol) empty = true;
        } else if (a > 0.0) {
          hi = std::min(hi, c / a);
        } else {
          lo = std::max(lo, c / a);
        }
        if (lo > hi + tol) empty = true;
      }
      if (empty) continue;
      verts.push_back(x0 + lo * u);
      verts.push_back(x0 + hi * u);
    }
  }
  std::vector<Vec3> unique;
  for (const Vec3& v : verts) {
    bool dup = false;
    for (const Vec3& w : unique) dup = dup || (v - w).squaredNorm() <= 1e-14;
    if (!dup && p.violation(v) <= 10.0 * tol + 1e-7) unique.push_back(v);
  }
  return unique;
}

}  // namespace

TEST(GcopterGeometry, BoxVertices) {
  const Box box{Vec3(-1, 0, 2), Vec3(3, 1, 5)};
  auto v = enumerateVertices(Polytope::fromBox(box));
  ASSERT_TRUE(v.ok()) << v.message;
  EXPECT_EQ(v.value.cols(), 8);
  for (int c = 0; c < 8; ++c) {
    const Vec3 corner((c & 1) ? box.hi.x() : box.lo.x(), (c & 2) ? box.hi.y() : box.lo.y(),
                      (c & 4) ? box.hi.z() : box.lo.z());
    EXPECT_TRUE(containsPoint(v.value, corner, 1e-9));
  }
}

TEST(GcopterGeometry, RandomPolytopesMatchBruteForce) {
  Rng rng(21);
  for (int trial = 0; trial < 40; ++trial) {
    const Vec3 centre(rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-5, 5));
    const Polytope p = randomPolytope(rng, centre, static_cast<int>(rng.integer(3, 20)));
    auto v = enumerateVertices(p);
    ASSERT_TRUE(v.ok()) << v.message;
    const auto ref = bruteForceVertices(p);
    EXPECT_EQ(static_cast<size_t>(v.value.cols()), ref.size()) << "trial " << trial;
    for (const Vec3& x : ref) EXPECT_TRUE(containsPoint(v.value, x, 1e-6)) << "trial " << trial;
    for (int i = 0; i < v.value.cols(); ++i) EXPECT_LE(p.violation(v.value.col(i)), 1e-8);
  }
}

TEST(GcopterGeometry, DegenerateFacesAndOverlaps) {
  // Cube with a duplicated face and a plane cutting exactly through one corner (4 planes
  // meet there): still the 8 corners.
  Polytope p = Polytope::fromBox({Vec3::Zero(), Vec3::Ones()});
  p.addHalfspace(Vec3::UnitX(), 1.0);
  p.addHalfspace(Vec3(1, 1, 1), 3.0);
  auto v = enumerateVertices(p);
  ASSERT_TRUE(v.ok());
  EXPECT_EQ(v.value.cols(), 8);
  // Two boxes overlapping in a sub-box.
  const Polytope a = Polytope::fromBox({Vec3(0, 0, 0), Vec3(2, 1, 1)});
  const Polytope b = Polytope::fromBox({Vec3(1.5, -1, 0), Vec3(2.5, 3, 1)});
  auto ov = enumerateVertices(intersect(a, b));
  ASSERT_TRUE(ov.ok());
  EXPECT_EQ(ov.value.cols(), 8);
  EXPECT_TRUE(containsPoint(ov.value, Vec3(1.5, 0, 0), 1e-9));
  EXPECT_TRUE(containsPoint(ov.value, Vec3(2, 1, 1), 1e-9));
}

TEST(GcopterGeometry, EmptyUnboundedAndMalformed) {
  const Polytope a = Polytope::fromBox({Vec3(0, 0, 0), Vec3(1, 1, 1)});
  const Polytope b = Polytope::fromBox({Vec3(1.2, 0, 0), Vec3(2, 1, 1)});
  auto e = enumerateVertices(intersect(a, b));
  EXPECT_EQ(e.status, Status::kInfeasible);
  EXPECT_EQ(e.value.cols(), 0);
  Polytope slab;
  slab.addHalfspace(Vec3::UnitZ(), 1.0);
  slab.addHalfspace(-Vec3::UnitZ(), 0.0);
  EXPECT_EQ(enumerateVertices(slab).status, Status::kInvalidInput);
  Polytope prism;  // triangle in xy, open along z
  prism.addHalfspace(Vec3(1, 0, 0), 1.0);
  prism.addHalfspace(Vec3(0, 1, 0), 1.0);
  prism.addHalfspace(Vec3(-1, -1, 0), 1.0);
  prism.addHalfspace(Vec3(0, 0, 1), 1.0);
  EXPECT_EQ(enumerateVertices(prism).status, Status::kInvalidInput);
  Polytope nan = a;
  nan.b(0) = std::nan("");
  EXPECT_EQ(enumerateVertices(nan).status, Status::kInvalidInput);
  EXPECT_EQ(enumerateVertices(Polytope()).status, Status::kInvalidInput);
}

TEST(GcopterGeometry, SphereToHullStaysInsideAndGradient) {
  Rng rng(4);
  const Polytope p = randomPolytope(rng, Vec3(1, 2, 3), 10);
  auto v = enumerateVertices(p);
  ASSERT_TRUE(v.ok());
  const Eigen::Matrix3Xd& V = v.value;
  const int k = static_cast<int>(V.cols());
  // Centroid coordinates give the vertex centroid.
  EXPECT_NEAR((sphereToHull(V, centroidSphereCoords(k)) - V.rowwise().mean()).norm(), 0.0, 1e-12);
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::VectorXd xi(k);
    for (int i = 0; i < k; ++i) xi(i) = rng.uniform(-3, 3);
    EXPECT_LE(p.violation(sphereToHull(V, xi)), 1e-9);
    const Vec3 gq(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    Eigen::VectorXd g = Eigen::VectorXd::Zero(k);
    sphereToHullGradient(V, xi, gq, g);
    EXPECT_NEAR(g.dot(xi), 0.0, 1e-10);  // |xi| does not move the point
    const double h = 1e-6;
    for (int i = 0; i < k; ++i) {
      Eigen::VectorXd xp = xi, xm = xi;
      xp(i) += h;
      xm(i) -= h;
      const double fd = gq.dot(sphereToHull(V, xp) - sphereToHull(V, xm)) / (2 * h);
      EXPECT_NEAR(g(i), fd, 1e-7 * (1 + std::abs(fd)));
    }
  }
  // Vertices themselves are reachable: xi = e_j maps to v_j.
  for (int j = 0; j < k; ++j) {
    EXPECT_NEAR((sphereToHull(V, Eigen::VectorXd::Unit(k, j)) - V.col(j)).norm(), 0.0, 1e-12);
  }
}

TEST(GcopterGeometry, TimeMapIsPositiveSmoothAndInvertible) {
  const double h = 1e-6;
  for (double tau = -20.0; tau <= 20.0; tau += 0.37) {
    const double T = timeFromTau(tau);
    EXPECT_GT(T, 0.0);
    EXPECT_NEAR(tauFromTime(T), tau, 1e-9 * (1 + std::abs(tau)));
    const double fd = (timeFromTau(tau + h) - timeFromTau(tau - h)) / (2 * h);
    EXPECT_NEAR(dTimeDTau(tau), fd, 1e-7 * (1 + std::abs(fd)));
  }
  // C^2 at the junction: value, first and second derivative match from both sides.
  EXPECT_DOUBLE_EQ(timeFromTau(0.0), 1.0);
  const double e = 1e-4;
  EXPECT_NEAR(dTimeDTau(e), dTimeDTau(-e), 3e-4);
  const double d2p = (dTimeDTau(2 * e) - dTimeDTau(e)) / e;
  const double d2m = (dTimeDTau(-e) - dTimeDTau(-2 * e)) / e;
  EXPECT_NEAR(d2p, 1.0, 1e-3);
  EXPECT_NEAR(d2m, 1.0, 1e-3);
}

TEST(GcopterGeometry, VerticesBitIdenticalToPlainLineClipping) {
  // Random polytopes, their pairwise overlaps (the back-end's case: many faces, most of them
  // redundant) and an axis-aligned box with parallel faces.
  Rng rng(77);
  std::vector<Polytope> cases{Polytope::fromBox({Vec3(-1, 0, 2), Vec3(3, 1, 5)})};
  for (int trial = 0; trial < 30; ++trial) {
    const Vec3 centre(rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-5, 5));
    const Polytope a = randomPolytope(rng, centre, static_cast<int>(rng.integer(3, 30)));
    const Vec3 shift(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    const Polytope b = randomPolytope(rng, centre + shift, static_cast<int>(rng.integer(3, 30)));
    cases.push_back(a);
    cases.push_back(intersect(a, b));
  }
  int compared = 0;
  for (size_t c = 0; c < cases.size(); ++c) {
    const auto v = enumerateVertices(cases[c], 1e-9);
    const auto ref = referenceLineClipping(cases[c], 1e-9);
    if (ref.empty()) {
      EXPECT_EQ(v.status, Status::kInfeasible) << "case " << c;
      continue;
    }
    ASSERT_TRUE(v.ok()) << "case " << c << ": " << v.message;
    ASSERT_EQ(static_cast<size_t>(v.value.cols()), ref.size()) << "case " << c;
    for (size_t i = 0; i < ref.size(); ++i)
      for (int r = 0; r < 3; ++r)
        ASSERT_EQ(v.value(r, static_cast<int>(i)), ref[i](r)) << "case " << c << " vertex " << i;
    ++compared;
  }
  EXPECT_GE(compared, 50);
}
