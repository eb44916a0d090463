# Piecewise-polynomial trajectory in R^3 (frame in header). Piece i lasts durations[i] and
# has coefficients for local time tau in [0, durations[i]]:
#   p(tau) = sum_k c_k tau^k,  k = 0..degree,
# stored row-major per piece as [x_0..x_degree, y_0..y_degree, z_0..z_degree], so
# coefficients has len(durations) * 3 * (degree + 1) entries. This is the one trajectory
# message: a knot-form trajectory (full-dynamics back-ends) sends its Hermite pieces here and
# its knots in `knots`, so every consumer can fly it and those that want them get the
# attitudes and inputs.
std_msgs/Header header
uint64 request_id
uint32 degree
float64[] durations
float64[] coefficients
KnotTrajectory knots
# Which stage produced it, its status (Status name, "success" when valid) and compute time.
string source
string status
float64 compute_time    # [s]
string message
string[] stat_names
float64[] stat_values
