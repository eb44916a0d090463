# Front-end parameters (mirrors the params structs; keys are checked, unknown keys are errors).
# Each section is passed to FrontEnd::configure() of the planner with that registry name.

# Plain A* on the 26-connected voxel grid (reference for JPS; same graph and goal rule).
astar:
  heuristic: euclidean        # euclidean | octile (octile = exact free-space grid distance, fewer expansions)
  tolerance_fallback: true    # goal voxel unreachable -> accept a free voxel within Problem::goal_tolerance
  simplify: true              # drop collinear path points
  shortcut: true              # line-of-sight shortcut on the inflated map
  max_expansions: 0           # per search; 0 = unlimited

# 3-D jump point search (same graph, goal rule and post-processing as astar).
jps:
  heuristic: euclidean        # euclidean | octile (octile roughly halves the maze time, same paths' cost)
  tolerance_fallback: true
  simplify: true
  shortcut: true
  max_expansions: 0

# RRT* (OMPL ompl::geometric::RRTstar), path-length objective.
rrt_star:
  time_budget: 0.2            # [s] anytime: runs for the whole budget (the paper's 0.2 s)
  max_iterations: 0           # 0 = unlimited; > 0 (with a non-binding time_budget) is reproducible
  range: 2.0                  # [m] max motion length; 0 = OMPL default (20% of the box extent)
  goal_bias: 0.05             # probability of sampling the goal
  rewire_factor: 1.1          # RRT* rewiring radius / k factor (> 1)
  k_nearest: true             # k-nearest rewiring (false: radius)
  delay_collision_checking: true
  goal_threshold: 0.0         # [m] OMPL goal threshold; 0 = Problem::goal_tolerance (clamped to it)
  simplify: true              # deterministic collinear + line-of-sight simplification
  connect_goal: true          # append the exact goal when the last segment is free

# From a geometric path to a timed reference (rest-to-rest minimum-jerk profile per segment).
time_parametrization:
  min_segment_duration: 0.05  # [s] shortest duration of one segment
  max_jerk: 10.0              # [m/s^3] peak jerk of each segment's profile (body rate ~ jerk/g)
  merge_distance: 1.0e-06     # [m] merge consecutive points closer than this
