# Training distribution (paper section 4.1): random obstacles in the middle sub-region, random
# start on the left, random goal on the right. A new layout every episode.
description: 4-8 random cylinders and boxes in the middle, at least 3 m apart; start left, goal right
arena: {x_min: -12.0, x_max: 12.0, y_min: -6.5, y_max: 6.5}
arena_height_m: 15.0
random_obstacles:
  count: [4, 8]
  region: {x_min: -8.0, x_max: 8.0, y_min: -6.0, y_max: 6.0}
  shapes:
    - {shape: cylinder, weight: 2.0, radius_m: [0.3, 0.6], height_m: [3.0, 6.0]}
    - {shape: box, weight: 1.0, size_x_m: [0.5, 1.2], size_y_m: [0.5, 1.2], yaw_rad: [-3.14159, 3.14159], height_m: [3.0, 6.0]}
  min_gap_m: 3.0
  clearance_m: 2.0
start_goal:
  start_region: {x_min: -11.0, x_max: -10.0, y_min: -5.0, y_max: 5.0}
  goal_region: {x_min: 10.0, x_max: 11.0, y_min: -5.0, y_max: 5.0}
  yaw_noise_rad: 0.5
