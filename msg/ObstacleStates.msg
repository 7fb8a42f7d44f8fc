# Every obstacle of the simulated world at the stamp's sim time, static layout first, then the
# moving ones: ground truth the sim publishes on ground_truth/obstacles for evaluation and
# recording only. Nothing in the navigation stack subscribes to it (a rostest checks).
std_msgs/Header header          # stamp: sim time; frame_id: odom
ObstacleState[] obstacles
float64 min_clearance_m         # metres: the episode's least true clearance so far (-1: none)
