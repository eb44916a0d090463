# Front-end path; velocities/accelerations/times are empty or as long as positions.
std_msgs/Header header
uint64 request_id
geometry_msgs/Point[] positions
geometry_msgs/Vector3[] velocities
geometry_msgs/Vector3[] accelerations
float64[] times            # [s]
# The requested goal in the planning frame (goal_given false: unknown, e.g. a path from
# another source). The back-end node's independent check requires the trajectory to end
# within pipeline.goal_tolerance of it.
geometry_msgs/Point goal
bool goal_given
# The requested velocity at the goal (planning frame; zero: stop there). The back-end ends
# with it at the path's last position, whatever velocity the path arrives with.
geometry_msgs/Vector3 goal_velocity
string planner
string backend            # back-end requested for this episode (forwarded)
uint64 seed
StageStatus result         # status as a constant (see StageStatus.msg)
string status              # "success" or "<stage>:<status name>" (results database form)
string message
float64 compute_time       # [s] wall time of the stage
diagnostic_msgs/KeyValue[] stats   # the stage's statistics (values: %.17g of a double)
# What this stage ran with: its planner's parameters (YAML mapping of the params struct, as
# ~applied_params/<name>) and the hash of the node's whole configuration (~config_hash).
string params
string config_hash
