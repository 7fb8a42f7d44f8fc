# One obstacle of the simulated world as it truly stands (ground truth, for evaluation only).
uint8 CYLINDER=0
uint8 BOX=1
uint8 shape
bool moving                     # true: a moving obstacle (scenario key moving_obstacles)
float64 x_m                     # metres, odom frame: centre of the footprint
float64 y_m
float64 vx_mps                  # m/s, odom frame (0 for static obstacles)
float64 vy_mps
float64 radius_m                # metres, cylinders
float64 size_x_m                # metres, boxes: extent along their own x axis
float64 size_y_m
float64 yaw_rad                 # radians, boxes
float64 height_m                # metres: a vertical prism from the ground to this height
