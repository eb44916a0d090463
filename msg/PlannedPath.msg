# Front-end path; velocities/accelerations/times are empty or as long as positions.
std_msgs/Header header
uint64 request_id
geometry_msgs/Point[] positions
geometry_msgs/Vector3[] velocities
geometry_msgs/Vector3[] accelerations
float64[] times            # [s]
string planner
string backend            # back-end requested for this episode (forwarded)
uint64 seed
string status              # "success" or the failure status name
string message
float64 compute_time       # [s] wall time of the stage
string[] stat_names
float64[] stat_values
