# The evaluation regime of the ECS-driven planner selector in which no fixed combination is
# perfect (README "Choosing a planner from the ECS"): the paper's maps, budgets and limits, but
# planned on 5 cm voxels instead of 10 cm (narrow gaps, indoor flight). Grid searches scale
# with the voxel count (8x here), sampling planners do not: JPS then times out in the long
# mazes, RRT* still fails in dense clutter, the kinodynamic lattices fail in clutter too.
# Planning only (fly: false), like config/sweeps/selector.yaml: the grid changes planning.
# Combinations: the four front-ends that succeed anywhere at 5 cm (A* timed out on every pilot
# map, SST fails most maps already at 10 cm) with GCOPTER (the back-end does not change
# front-end timeouts; with JPS, RRT* and MPL GCOPTER succeeded wherever ALTRO did in every pilot).
#   scripts/quadplan bench --config config/sweeps/selector_fine.yaml --jobs 1 \
#       --out out/selector_fine/results.db
#   scripts/quadplan recommend --train out/selector_fine/results.db \
#       --out config/selector_model_fine.yaml
#   scripts/quadplan recommend --model config/selector_model_fine.yaml \
#       --evaluate out/selector_fine/results.db
name: selector_fine
seed: 1820
generate_config: config/selector_mapgen_fine.yaml   # config/mapgen.yaml at 0.05 m
planner_config:
  pipeline:
    grid: {resolution: 0.05}     # [m] planning grid = the generator's grid
maps:
  maze:
    count: 22
    p: {min: 0.0, max: 0.7}      # wall-deletion probability, spread evenly over the maps
  obstacles:
    count: 26                    # total occupancy drawn per map in [0, 0.25] (the paper's)
  real:
    count: 8                     # windows of every shipped cloud
    clouds: auto
combos:
  - "jps+gcopter"
  - "rrt_star+gcopter"
  - "mpl+gcopter"
  - "dispersion+gcopter"
episodes_per_map: 1
fly: false
budgets:
  episode_timeout_s: 120
  generate_timeout_s: 600
  memory_mb: 8192
