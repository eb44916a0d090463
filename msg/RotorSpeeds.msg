# Rotor speeds [RPM] in the rotor order of quadplan::RotorGeometry
# (layout "x": 0 front-left, 1 back-left, 2 back-right, 3 front-right;
#  layout "+": 0 front, 1 left, 2 back, 3 right; rotors 0 and 2 spin counter-clockwise).
# As a command (topic rotor_speed_cmd): armed = false stops the motors, armed = true clamps
# every entry to [rpm_min, rpm_max]. header.stamp = stamp of the odometry it answers (the
# simulator's lock-step waits for it). As simulator output (topic rotor_speeds): the actual
# rotor speeds, the electrical power they draw, and the energy and the rpm^3 integral so far
# (running sums, so that a subscriber that misses messages still measures a flight exactly).
std_msgs/Header header
bool armed
float64[] rpm
float64 electrical_power  # [W] simulator output only: shaft power / flight.powertrain_efficiency
float64 energy  # [J] simulator output only: electrical energy since the last set_state (power at the start of each physics step x its dt, as the in-process flight sums it)
float64 rpm3_integral  # [RPM^3 s] simulator output only: integral of the rotors' mean rpm^3 since the last set_state (same left-point rule as energy)
