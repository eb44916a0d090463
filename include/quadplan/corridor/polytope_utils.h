// Small H-polytope helpers for corridors: segment clipping and the Chebyshev
// centre (largest inscribed ball) by a tiny dense simplex.
#pragma once

#include "quadplan/core/types.h"

namespace quadplan {

// Parameter interval [t0, t1] within [0, 1] of the points p + t (q - p) inside `poly` (with
// tolerance tol); returns false if empty.
bool clipSegment(const Polytope& poly, const Vec3& p, const Vec3& q, double* t0, double* t1,
                 double tol = 1e-9);

struct ChebyshevBall {
  Vec3 center = Vec3::Zero();
  double radius = -1.0;  // <= 0: no interior point (or empty); capped at the requested cap
  bool ok = false;       // false: the LP failed (iteration limit, no faces)
};

// Largest ball {x : |x - c| <= r} inside the polytope (unit normals assumed): the LP
//   max r  s.t.  A_i c + r <= b_i,  r <= radius_cap
// solved exactly by a dense two-sided-free simplex with Bland's rule. The variables are shifted
// so the origin is feasible (c = hint + c+ - c-, r = r0 + r' with r0 below every slack), so no
// phase 1 is needed. Unbounded polytopes are fine thanks to the cap. A positive radius proves
// the polytope has an interior point (the returned centre).
ChebyshevBall chebyshevCenter(const Polytope& poly, double radius_cap = 1e3,
                              const Vec3& hint = Vec3::Zero());

}  // namespace quadplan
