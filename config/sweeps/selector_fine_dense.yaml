# The fine-grid selector regime (config/sweeps/selector_fine.yaml) extended beyond the paper's
# ECS range: obstacle maps denser than the paper's (total occupancy [0.25, 0.45]), same 5 cm
# grid, budgets, combinations. Run into the same database as selector_fine.yaml; the model
# config/selector_model_fine.yaml is trained on both (README "Choosing a planner from the ECS").
#   scripts/quadplan bench --config config/sweeps/selector_fine_dense.yaml --jobs 1 \
#       --out out/selector_fine/results.db
name: selector_fine_dense
seed: 1821
generate_config: config/selector_mapgen_fine_dense.yaml   # occupancy [0.25, 0.45] at 0.05 m
planner_config:
  pipeline:
    grid: {resolution: 0.05}     # [m] planning grid = the generator's grid
maps:
  obstacles:
    count: 8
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
