# Generalization scenario 2 (paper section 4.4): dense, heterogeneous obstacles with circular,
# square and rectangular sections, a fresh layout per episode; never used for training or tuning.
description: dense heterogeneous circular, square and rectangular sections
arena: {x_min: -12.0, x_max: 12.0, y_min: -6.5, y_max: 6.5}
arena_height_m: 15.0
random_obstacles:
  count: [14, 18]
  region: {x_min: -8.5, x_max: 8.5, y_min: -6.0, y_max: 6.0}
  shapes:
    - {shape: cylinder, weight: 1.0, radius_m: [0.25, 0.8], height_m: [2.5, 7.0]}
    - {shape: box, weight: 1.0, square: true, size_x_m: [0.5, 1.4], yaw_rad: [-3.14159, 3.14159], height_m: [2.5, 7.0]}
    - {shape: box, weight: 1.0, size_x_m: [0.4, 0.8], size_y_m: [1.2, 2.4], yaw_rad: [-3.14159, 3.14159], height_m: [2.5, 7.0]}
  min_gap_m: 2.3
  clearance_m: 2.0
start_goal:
  start_region: {x_min: -11.0, x_max: -10.0, y_min: -4.0, y_max: 4.0}
  goal_region: {x_min: 10.0, x_max: 11.0, y_min: -4.0, y_max: 4.0}
  yaw_noise_rad: 0.2
