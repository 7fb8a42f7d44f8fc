# Validation family (never trained on): a dense forest of 18-28 trunks and poles of 0.05-0.5 m
# radius, gaps down to 2.3 m, start and goal anywhere, walled arena.
description: dense forest of 18-28 cylinders, gaps >= 2.3 m, walled arena
arena: {x_min: -12.0, x_max: 12.0, y_min: -6.5, y_max: 6.5}
arena_walls: {thickness_m: 0.2, height_m: 5.0}
random_obstacles:
  count: [18, 28]
  region: {x_min: -11.0, x_max: 11.0, y_min: -5.5, y_max: 5.5}
  shapes:
    - {shape: cylinder, weight: 1.0, radius_m: [0.05, 0.5], height_m: [2.0, 8.0]}
  min_gap_m: 2.3
  clearance_m: 1.6
  on_path_fraction: 0.2
  on_path_offset_m: [0.0, 1.5]
start_goal:
  anywhere: {margin_m: 1.5, distance_m: [10.0, 22.0]}
  yaw_noise_rad: 3.14159
feasibility: {clearance_m: 1.15, max_path_m: 24.0}
