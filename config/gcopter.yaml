# GCOPTER-style back-end (MINCO s = 3 + L-BFGS + post-check). Mirrors
# quadplan::gcopter::GcopterParams (include/quadplan/backend/gcopter/params.h); defaults from
# GUIDE §5 / Wang et al., T-RO 2022. v_max comes from the problem's DynamicLimits.

# --- cost ---------------------------------------------------------------------------------
time_weight: 20.0          # [1/s] rho: weight of the total duration
samples_per_piece: 16      # [-] K: penalty quadrature intervals per piece
smoothing: 0.01            # [-] mu of the C2 smoothed exact penalty
weight_corridor: 10000.0   # [-] corridor faces (violation in m)
weight_speed: 10000.0      # [-] |v|^2 - v_max^2
weight_thrust: 100000.0    # [-] f - f_max, f_min - f (N)
weight_body_rate: 10000.0  # [-] |w|^2 - w_max^2
weight_tilt: 10000.0       # [-] cos(tilt_max) - cos(tilt)
sphere_norm_weight: 1.0    # [-] (|xi|^2 - 1)^2 keeps the waypoint coordinates scaled
max_piece_length: .inf     # [m] pieces per polytope = 1 + floor(path length / this)

# --- limits ---------------------------------------------------------------------------------
# Mass, drag and the maximum thrust (4 k_f rpm_max^2) come from the vehicle model.
min_thrust: 2.0            # [N] planning floor, away from free fall (vehicle's own ~0.24 N)
max_body_rate: 2.1         # [rad/s]
max_tilt: 1.05             # [rad]

# --- optimiser ------------------------------------------------------------------------------
optimizer: lbfgs           # lbfgs (hand-written, Lewis-Overton weak Wolfe) | ceres
rel_cost_tol: 1.0e-5       # [-] relative cost decrease that counts as converged
max_iterations: 5000       # [-] per attempt
lbfgs_memory: 32           # [-] L-BFGS history
lbfgs_past: 3              # [-] window of the relative decrease test (lbfgs only)

# --- initial guess --------------------------------------------------------------------------
init_speed_ratio: 0.5      # [-] durations = distance / (ratio * v_max)
init_min_duration: 0.5     # [s] floor: tiny initial pieces are very stiff (energy ~ T^-5)
init_rel_cost_tol: 1.0e-6  # [-] shortest path through the overlaps
init_length_smoothing: 0.001  # [m]

# --- geometry -------------------------------------------------------------------------------
vertex_tol: 1.0e-9         # [m] vertex enumeration tolerance
bounding_margin: 20.0      # [m] box closing unbounded polytopes
endpoint_tol: 0.001        # [m] start/goal may lie this far outside their polytope
prune_length: 0.1          # [m] drop polytopes the initial path crosses for less (0: off)

# --- post-check and retries -----------------------------------------------------------------
check:
  sample_dt: 0.001         # [s]
  corridor_tol: 0.01       # [m]
  relative_tol: 0.05       # [-] on speed, thrust, body rate, tilt
  endpoint_tol: 0.05       # [m]
  endpoint_vel_tol: 0.1    # [m/s]
  check_map: true
  max_samples: 2000000
max_retries: 2             # re-optimise with heavier penalties after a failed check
retry_weight_factor: 10.0  # penalty weights x this per retry
retry_piece_length: 2.0    # [m] fallback stage: split polytopes into pieces of this length
