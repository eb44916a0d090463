# A tiny sweep for the batch-vs-node-graph equivalence test (deterministic planners only:
# RRT* with a time budget is not reproducible by design).
name: tiny
seed: 5
maps:
  maze: {count: 1, p: 0.1}
  obstacles: {count: 1}
combos: [jps+gcopter, jps+none]
fly: true
store_trajectories: true
budgets: {episode_timeout_s: 120, generate_timeout_s: 120, memory_mb: 4096}
