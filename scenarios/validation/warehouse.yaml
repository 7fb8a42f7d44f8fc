# Validation family (never trained on): shelving rows (long thin boxes at any angle) and pallets,
# the arena boundary invisible (no walls), start and goal anywhere.
description: 3-8 long shelves (0.4 x 3-5 m) and 2-8 pallets, unwalled arena
arena: {x_min: -12.0, x_max: 12.0, y_min: -6.5, y_max: 6.5}
random_obstacles:
  count: [6, 14]
  region: {x_min: -10.5, x_max: 10.5, y_min: -5.0, y_max: 5.0}
  shapes:
    - {shape: box, weight: 1.0, size_x_m: [3.0, 5.0], size_y_m: [0.3, 0.5], yaw_rad: [-3.14159, 3.14159], height_m: [2.0, 4.0]}
    - {shape: box, weight: 1.0, square: true, size_x_m: [0.8, 1.4], yaw_rad: [-3.14159, 3.14159], height_m: [1.7, 2.5]}
  min_gap_m: 2.4
  clearance_m: 1.6
  on_path_fraction: 0.25
  on_path_offset_m: [0.0, 1.0]
start_goal:
  anywhere: {margin_m: 1.5, distance_m: [8.0, 22.0]}
  yaw_noise_rad: 3.14159
feasibility: {clearance_m: 1.15, max_path_m: 24.0}
