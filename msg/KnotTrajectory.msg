# The knot form of a trajectory (quadplan::KnotSequence): states and inputs of a full-dynamics
# back-end at a fixed step, knot k at t = k dt from the trajectory's start. Interpolation:
# position by the quintic Hermite between knots (the pieces of the enclosing
# PolynomialTrajectory), attitude by slerp, body rate linearly, rotor thrusts held per step.
# Empty (no positions) when the trajectory is a plain polynomial.
float64 dt                               # [s]
geometry_msgs/Point[] positions
geometry_msgs/Vector3[] velocities       # [m/s]
geometry_msgs/Vector3[] accelerations    # [m/s^2]
geometry_msgs/Quaternion[] attitudes     # body -> world; empty or one per knot
geometry_msgs/Vector3[] body_rates       # [rad/s] body frame; empty or one per knot
float64[] rotor_thrusts                  # [N] 4 per step (knots - 1), or empty
