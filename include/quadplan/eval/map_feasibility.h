// The paper's map filter for the generators: JPS finds a path on the inflated map within the
// goal tolerance. It lives here, above both mapgen and the front-ends, and is injected through
// MapGenHooks::feasible.
#pragma once

#include "quadplan/mapgen/feasibility.h"
#include "quadplan/mapgen/mapgen.h"

namespace quadplan {

// Falls back to gridReachable when no "jps" is registered.
FeasibilityPredicate makeJpsFeasibility(double goal_tolerance);

// The hooks the product uses: JPS feasibility and the cloud loader of map/cloud_io.
MapGenHooks productMapGenHooks(const MapGenParams& params);

}  // namespace quadplan
