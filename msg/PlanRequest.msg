# Start/goal request to the front-end node. request_id is echoed by every stage.
std_msgs/Header header
uint64 request_id
geometry_msgs/Point start
geometry_msgs/Vector3 start_velocity
geometry_msgs/Point goal
uint64 seed
# Planner names; empty = the node's default (~frontend / ~backend parameters).
string frontend
string backend
