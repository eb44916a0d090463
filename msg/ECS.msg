# Environment Complexity Signature of a map (paper eqs. (1)-(3)).
std_msgs/Header header
float64 density            # occupied share of the box, [0, 1]
float64 clutter            # r / largest free distance; 0 empty map, inf if nothing is free
float64 structure          # share of occupied voxels with a free 6-neighbour, [0, 1]
int64 occupied             # occupied ECS voxels N
int64 voxels               # voxels in the box
float64 resolution         # [m] ECS voxel size
float64 robot_radius       # [m]
geometry_msgs/Point origin # [m] box lower corner
geometry_msgs/Vector3 size # [m] box extent
# "success", or the failure status name (e.g. invalid_input) with a reason in message.
string status
string message
