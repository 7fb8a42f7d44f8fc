# Broad training family: one or two walls across the start-goal line, each with one or two
# openings of 2.4-4 m (the only way through), plus light clutter; walled arena.
description: 1-2 walls with 1-2 openings across the route, 0-6 obstacles, walled arena
arena: {x_min: -12.0, x_max: 12.0, y_min: -6.5, y_max: 6.5}
arena_walls: {thickness_m: 0.2, height_m: 5.0}
walls:
  - {count: [1, 2], orientation: across, position: [0.25, 0.75], angle_jitter_rad: [0.0, 0.5],
     length_m: 30.0, thickness_m: [0.15, 0.4], height_m: [2.0, 6.0], openings: [1, 2],
     opening_m: [2.4, 4.0]}
random_obstacles:
  count: [0, 6]
  region: {x_min: -11.0, x_max: 11.0, y_min: -5.5, y_max: 5.5}
  shapes:
    - {shape: cylinder, weight: 1.0, radius_m: [0.1, 0.7], height_m: [1.6, 7.0]}
    - {shape: box, weight: 1.0, size_x_m: [0.4, 1.5], size_y_m: [0.4, 1.5], yaw_rad: [-3.14159, 3.14159], height_m: [1.6, 7.0]}
  min_gap_m: 2.3
  clearance_m: 1.6
start_goal:
  anywhere: {margin_m: 1.5, distance_m: [8.0, 22.0]}
  yaw_noise_rad: 3.14159
feasibility: {clearance_m: 1.15, max_path_m: 24.0}
