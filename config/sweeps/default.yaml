# The embedded demo sweep: 2 maze + 2 obstacle + 2 real maps x three combinations (a graph
# search, a sampling and a motion-primitive front-end; both back-ends), each successful
# trajectory flown on the simulator. Through the ROS node graph a flown episode takes ~40 s of
# wall time on 2 cores, so the demo keeps to 18 episodes (~12 min); `--combos all` runs every
# registered combination (README "Results on this machine").
#   scripts/quadplan bench --config config/sweeps/default.yaml --out out/demo/results.db
# Keys and defaults: docs/benchmark.md. Relative paths are relative to the repository root;
# ${repo} and ${realmaps} (../shared/realmaps, or $QUADPLAN_SHARED_DIR/realmaps) expand.
name: demo
seed: 1                          # base seed: map and episode seeds derive from it (SHA-256)
maps:
  maze:
    count: 2
    p: {min: 0.0, max: 0.5}      # wall-deletion probability, spread evenly over the maps
  obstacles:
    count: 2
  real:
    count: 2
    clouds: auto                 # every cloud in ${realmaps}; or a list of files
generate_config: null            # YAML passed to `generate --config` (null: generator defaults)
combos: [jps+gcopter, rrt_star+gcopter, mpl+altro]   # or all: every registered front-end x back-end
include_frontend_only: false     # true: 'all' also runs FRONTEND+none
planner_config: {}               # nested YAML passed to `plan --config` for every combination
combo_params: {}                 # per combination overrides, e.g. {"jps+gcopter": {gcopter: {time_weight: 30}}}
episodes_per_map: 1              # episode seeds per map and combination
fly: true                        # fly successful trajectories (plan --fly)
store_trajectories: false        # also store path/corridor/trajectory JSON per run
budgets:
  episode_timeout_s: 120         # wall-time cap per episode subprocess (s)
  generate_timeout_s: 300        # wall-time cap per map generation (s)
  memory_mb: 4096                # address-space cap per subprocess (MB)
  episodes_per_process: 12       # a map's episodes per plan-batch process (1: one process each)
