# Generalization scenario 1 (paper section 4.4): sparse, homogeneous cylinders, a fresh layout per
# episode; never used for training or tuning.
description: sparse homogeneous cylinders
arena: {x_min: -12.0, x_max: 12.0, y_min: -6.5, y_max: 6.5}
arena_height_m: 15.0
random_obstacles:
  count: [6, 8]
  region: {x_min: -8.0, x_max: 8.0, y_min: -6.0, y_max: 6.0}
  shapes:
    - {shape: cylinder, weight: 1.0, radius_m: 0.4, height_m: 5.0}
  min_gap_m: 3.0
  clearance_m: 2.0
start_goal:
  start_region: {x_min: -11.0, x_max: -10.0, y_min: -4.0, y_max: 4.0}
  goal_region: {x_min: 10.0, x_max: 11.0, y_min: -4.0, y_max: 4.0}
  yaw_noise_rad: 0.2
