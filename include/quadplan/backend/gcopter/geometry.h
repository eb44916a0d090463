// Small 3-D H-polytope utilities for the GCOPTER back-end: vertex enumeration of corridor
// overlaps, and the unconstrained parametrisations of waypoints and durations.
#pragma once

#include <Eigen/Core>

#include "quadplan/core/result.h"
#include "quadplan/core/types.h"

namespace quadplan {
namespace gcopter {

// Adds the six faces of `box` (keeps unbounded corridor cells finite).
Polytope clipToBox(const Polytope& p, const Box& box);

// Vertices (3 x k) of the bounded polytope {x : A x <= b}.
//
// Method: every vertex lies on the line where two faces meet, so for each pair of
// non-parallel faces the line is clipped against all other half-spaces (O(m) per pair); a
// non-empty clipped segment contributes its two end points. Points closer than `merge_tol`
// are merged. O(m^3) in the worst case with one dot product per check, which beats
// triple-plane intersection (O(m^4)) and needs no hull code.
//
// Returns kInfeasible if the polytope is empty (no vertex; includes overlaps that vanish
// within `tol`), kInvalidInput if it has no faces, non-finite entries, or is unbounded.
Result<Eigen::Matrix3Xd> enumerateVertices(const Polytope& p, double tol = 1e-9,
                                           double merge_tol = 1e-7);

// Sphere-to-simplex map onto conv(V) (V = 3 x k vertices): u = xi / |xi| lies on the unit
// sphere, so the weights u_j^2 sum to one and
//   q(xi) = v_0 + sum_{j=1}^{k-1} u_j^2 (v_j - v_0)
// covers the whole convex hull (u_0^2 is the weight of v_0). Smooth for xi != 0; the cost is
// invariant to |xi|, which a separate norm term keeps near 1.
Vec3 sphereToHull(const Eigen::Matrix3Xd& V, const Eigen::Ref<const Eigen::VectorXd>& xi);
// Adds dL/dxi given dL/dq to *grad_xi (size k).
void sphereToHullGradient(const Eigen::Matrix3Xd& V, const Eigen::Ref<const Eigen::VectorXd>& xi,
                          const Vec3& grad_q,
                          Eigen::Ref<Eigen::VectorXd> grad_xi);
// xi with q(xi) = vertex centroid (every weight 1/k).
Eigen::VectorXd centroidSphereCoords(int k);

// Smooth positive map R -> (0, inf) for durations, C^2 at 0 with T(0) = 1:
//   T(tau) = tau^2/2 + tau + 1          for tau > 0   (quadratic growth, not exponential,
//   T(tau) = 1 / (tau^2/2 - tau + 1)    for tau <= 0   so line searches stay tame)
double timeFromTau(double tau);
double dTimeDTau(double tau);
double tauFromTime(double T);  // inverse, T > 0

}  // namespace gcopter
}  // namespace quadplan
