# Safe-flight-corridor parameters (mirrors EllipsoidDecompositionParams; unknown keys are errors).
# Each section is passed to CorridorGenerator::configure() of the generator with that name.

# Ellipsoid-based convex decomposition (Liu et al., RA-L 2017) on surface voxels of the inflated map.
ellipsoid:
  local_xy_half: 2.0          # [m] local box half-size in x and y around each seed segment
  local_z_up: 1.0             # [m] local box extent above the seed segment
  local_z_down: 1.0           # [m] local box extent below the seed segment
  map_margin: 0.025           # [m] keep polytopes this far inside the map box (back-end tolerance)
  voxel_margin: false         # true: keep whole voxels out (thin overlaps on grazing paths); false: centres
  prune: true                 # remove polytopes whose neighbours overlap and cover their part of the path
  min_overlap_radius: 0.01    # [m] required inscribed-ball radius of consecutive overlaps (else kInfeasible)
