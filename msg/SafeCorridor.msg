# Safe flight corridor with the timed reference it was built on (so the back-end needs one
# message). t_start/t_end: time window of the reference inside each polytope [s].
std_msgs/Header header
uint64 request_id
HPolytope[] polytopes
float64[] t_start
float64[] t_end
PlannedPath reference
string generator
string status
string message
float64 compute_time       # [s]
string[] stat_names
float64[] stat_values
