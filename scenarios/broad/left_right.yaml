# Broad training family: the paper's task shape (start on the left, goal on the right of a
# 24 x 13 m arena whose boundary no sensor sees), with clutter from sparse to dense, gaps down to
# 2.3 m and obstacles on the straight line. Not the paper's evaluation scenarios: other counts,
# shapes, regions and rules, and never their seeds or layouts.
description: start left, goal right, 2-20 mixed obstacles, gaps >= 2.3 m, unwalled arena
arena: {x_min: -12.0, x_max: 12.0, y_min: -6.5, y_max: 6.5}
random_obstacles:
  count: [2, 20]
  region: {x_min: -9.0, x_max: 9.0, y_min: -6.0, y_max: 6.0}
  shapes:
    - {shape: cylinder, weight: 1.0, radius_m: [0.05, 0.15], height_m: [1.6, 7.0]}
    - {shape: cylinder, weight: 2.0, radius_m: [0.15, 0.9], height_m: [1.6, 7.0]}
    - {shape: box, weight: 1.0, square: true, size_x_m: [0.4, 1.6], yaw_rad: [-3.14159, 3.14159], height_m: [1.6, 7.0]}
    - {shape: box, weight: 1.0, size_x_m: [0.3, 0.9], size_y_m: [1.0, 3.0], yaw_rad: [-3.14159, 3.14159], height_m: [1.6, 7.0]}
  min_gap_m: 2.3
  clearance_m: 1.6
  on_path_fraction: 0.3
  on_path_offset_m: [0.0, 1.2]
start_goal:
  start_region: {x_min: -11.0, x_max: -9.5, y_min: -5.0, y_max: 5.0}
  goal_region: {x_min: 9.5, x_max: 11.0, y_min: -5.0, y_max: 5.0}
  yaw_noise_rad: 1.0
feasibility: {clearance_m: 1.15, max_path_m: 24.0}
