# SO(3) tracker (quadplan::TrackerParams, section `tracker`) and the in-process flight runner
# (quadplan::FlightOptions, section `flight`). Gains start from the authors' Falcon 250
# configuration; with the Falcon 250 model they give < 1 cm mean error on a 3 m/s figure-eight.
tracker:
  kx: [6.0, 6.0, 8.0]          # [1/s^2] position gain per unit mass
  kv: [3.0, 3.0, 3.5]          # [1/s] velocity gain per unit mass
  kR: [1.2, 1.2, 1.0]          # [N m/rad] attitude gain (roll, pitch, yaw)
  kOmega: [0.13, 0.13, 0.1]    # [N m s/rad] body-rate gain
  max_tilt: 1.05               # [rad] largest commanded thrust tilt
  min_vertical_accel: 1.0      # [m/s^2] floor of the commanded vertical thrust acceleration
  max_position_error: 2.0      # [m] clamp of the position error (0 = none)
  max_velocity_error: 4.0      # [m/s] clamp of the velocity error (0 = none)
  min_thrust_ratio: 0.2        # [-] collective thrust floor / weight (keeps moment authority)
  jerk_feedforward: true       # body-rate feed-forward from the reference jerk
  supervisor:
    takeoff_height: 1.0            # [m] climb when a takeoff request gives height <= 0
    takeoff_speed: 0.5             # [m/s] mean climb speed
    land_speed: 0.4                # [m/s] descent speed
    goto_speed: 1.0                # [m/s] mean speed of go-to moves
    min_move_duration: 1.0         # [s] shortest takeoff / go-to move
    done_position_tolerance: 0.1   # [m] a move is done within this distance ...
    done_velocity_tolerance: 0.2   # [m/s] ... and below this speed
    settle_timeout: 3.0            # [s] after the reference ends, report done anyway
    max_start_distance: 0.5        # [m] refuse trajectories starting farther away
    touchdown_velocity: 0.1        # [m/s] landed when slower than this ...
    touchdown_depth: 0.2           # [m] ... with the reference this far below ...
    touchdown_time: 0.5            # [s] ... for this long

flight:
  sim_rate: 1000          # [Hz] RK4 rate
  control_rate: 500       # [Hz] tracker rate (sim_rate / control_rate must be an integer)
  hover_after: 2.0        # [s] hold at the end point after the trajectory
  check_collision: true   # vehicle sphere against the raw (not inflated) map
  stop_on_crash: true     # end the flight at the first crash
  divergence_error: 5.0   # [m] tracking error that counts as a crash
  log_rate: 0.0           # [Hz] logged samples (0 = none)
