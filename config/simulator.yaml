# Quadrotor simulator settings (quadplan::SimParams, section `simulator`), read by the
# quadrotor_simulator node (~sim_config). The vehicle itself (Falcon 250 v2: mass, inertia,
# rotor coefficients and limits) is the `vehicle` section of config/pipeline.yaml, stated once.
simulator:
  rate: 1000                # [Hz] RK4 integration rate
  ground_enabled: false     # flat ground plane (the simulator node turns it on)
  ground_height: 0.0        # [m] lowest z of the body origin
  ground_crash_speed: 2.0   # [m/s] touchdown faster than this counts as a crash
