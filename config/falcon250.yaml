# Falcon 250 v2 quadrotor (GUIDE §5) and the simulator settings.
# Mirrors quadplan::VehicleModel (section `vehicle`) and quadplan::SimParams (`simulator`).
# Check: hover speed sqrt(m g / (4 k_f)) = sqrt(1.5 * 9.81 / 4 / 2.63e-8) = 11 830 RPM,
# max total thrust 4 k_f rpm_max^2 = 30.7 N (thrust / weight 2.1). The loader refuses a
# vehicle whose max thrust does not exceed its weight.
vehicle:
  mass: 1.5                           # [kg]
  inertia: [6.7e-3, 7.0e-3, 6.3e-3]   # [kg m^2] principal moments, body x y z
  thrust_coefficient: 2.63e-8         # [N/RPM^2] rotor thrust = k_f rpm^2
  moment_coefficient: 2.8e-10         # [N m/RPM^2] rotor drag moment = k_m rpm^2
  arm_length: 0.125                   # [m] centre to rotor hub
  motor_time_constant: 0.05           # [s] first-order rotor speed lag
  rpm_min: 1500                       # [RPM] idle speed while armed
  rpm_max: 17096                      # [RPM] full throttle
  layout: "x"                         # "x" or "+"; rotor order in dynamics/vehicle_model.h
  drag_coefficient: [0.0, 0.0, 0.0]   # [N s/m] linear drag per body axis (0 = off)
  gravity: 9.81                       # [m/s^2]
  radius: 0.2                         # [m] collision sphere (planning, checks, crash test)

simulator:
  rate: 1000                # [Hz] RK4 integration rate
  ground_enabled: false     # flat ground plane (the simulator node turns it on)
  ground_height: 0.0        # [m] lowest z of the body origin
  ground_crash_speed: 2.0   # [m/s] touchdown faster than this counts as a crash
