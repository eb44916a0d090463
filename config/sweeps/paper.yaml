# The paper's sweep (§V-A): 600 maze + 600 obstacle + 600 real maps of 20 x 10 x 5 m, every
# front-end x back-end combination (5 x 2 = 10 once all planners are registered), flown.
#   scripts/quadplan bench --config config/sweeps/paper.yaml --out out/paper/results.db \
#       [--scheduler tcp://HOST:8786]
# Identical (same experiment key) to: scripts/quadplan bench
#   --maps maze:600,obstacles:600,real:600 --combos all --out ...
# The planners' paper settings (front-end timeout 0.2 s, goal tolerance 1 m, v_max 3 m/s,
# a_max 2 m/s^2, ALTRO dt 0.1 s, robot radius 0.2 m, inflation 0.3 m, ECS grid 0.1 m) are the
# defaults of the C++ parameter structs, so planner_config stays empty here.
name: paper
seed: 1
maps:
  maze:
    count: 600
    p: {min: 0.0, max: 0.5}      # the paper does not state its range
  obstacles:
    count: 600
  real:
    count: 600
    clouds: auto                 # cycles over the clouds in ${realmaps}; window seeds per map
generate_config: null
combos: all
include_frontend_only: false
planner_config: {}
combo_params: {}
episodes_per_map: 1
fly: true
store_trajectories: false
budgets:
  episode_timeout_s: 120
  generate_timeout_s: 300
  memory_mb: 4096
