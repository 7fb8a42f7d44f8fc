# What the safety filter did with one command.
std_msgs/Header header
uint8 PASSED=0                  # requested command is collision-free over the horizon
uint8 MODIFIED=1                # replaced by the nearest collision-free candidate
uint8 STOPPED=2                 # no candidate was free: zero velocity
uint8 STALE=3                   # inputs stale: zero velocity
uint8 BYPASS=4                  # filter configured as pass-through
uint8 action
geometry_msgs/Twist requested   # m/s, rad/s
geometry_msgs/Twist applied     # m/s, rad/s
float32 min_clearance_m         # metres, smallest clearance along the applied command's sweep
uint32 candidates_checked
float32 check_ms                # milliseconds spent checking
