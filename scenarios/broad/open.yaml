# Broad training family: open arena with at most a few obstacles; start and goal anywhere, any
# start yaw. Teaches the approach to the goal from every direction. Walls along the arena
# boundary make the geofence visible (docs/training.md).
description: 0-3 obstacles, start and goal anywhere (any direction, any yaw), walled arena
arena: {x_min: -12.0, x_max: 12.0, y_min: -6.5, y_max: 6.5}
arena_walls: {thickness_m: 0.2, height_m: 5.0}
random_obstacles:
  count: [0, 3]
  region: {x_min: -10.5, x_max: 10.5, y_min: -5.0, y_max: 5.0}
  shapes:
    - {shape: cylinder, weight: 1.0, radius_m: [0.1, 0.8], height_m: [1.6, 7.0]}
    - {shape: box, weight: 1.0, size_x_m: [0.4, 2.5], size_y_m: [0.4, 2.5], height_m: [1.6, 7.0]}
  min_gap_m: 2.3
  clearance_m: 1.6
  on_path_fraction: 0.6
  on_path_offset_m: [0.0, 0.8]
start_goal:
  anywhere: {margin_m: 1.5, distance_m: [5.0, 22.0]}
  yaw_noise_rad: 3.14159
feasibility: {clearance_m: 1.15, max_path_m: 24.0}
