# Tracker state, published (latched) by the tracker node on every change and at ~status_rate.
std_msgs/Header header
string mode                   # idle, takeoff, hover, goto, trajectory, land, estop
bool armed
uint32 command_id             # increments with every accepted command (0: none yet)
string command                # name of the last accepted command
bool command_done             # the last command finished (settled, trajectory ended, landed)
float64 command_time          # [s] tracker time (odometry stamp) when it was accepted
float64 tracking_error        # [m] |p - p_ref| at the last odometry
float64 tracking_error_mean   # [m] over the last command while it was active
float64 tracking_error_max    # [m]
geometry_msgs/Point reference # [m] current reference position
string message                # why the last command finished or was refused
