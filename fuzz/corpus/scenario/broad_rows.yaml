# Broad training family: one to three rows of pillars (fences, colonnades) across the route with
# gaps of 2.3-3.5 m between pillars, plus light clutter; walled arena.
description: 1-3 pillar rows across the route, gaps 2.3-3.5 m, 0-4 obstacles, walled arena
arena: {x_min: -12.0, x_max: 12.0, y_min: -6.5, y_max: 6.5}
arena_walls: {thickness_m: 0.2, height_m: 5.0}
rows:
  - {count: [1, 3], orientation: across, position: [0.2, 0.8], angle_jitter_rad: [0.0, 0.6],
     length_m: 30.0, gap_m: [2.3, 3.5], radius_m: [0.05, 0.5], height_m: [1.6, 6.0]}
random_obstacles:
  count: [0, 4]
  region: {x_min: -11.0, x_max: 11.0, y_min: -5.5, y_max: 5.5}
  shapes:
    - {shape: cylinder, weight: 1.0, radius_m: [0.1, 0.7], height_m: [1.6, 7.0]}
  min_gap_m: 2.3
  clearance_m: 1.6
start_goal:
  anywhere: {margin_m: 1.5, distance_m: [8.0, 22.0]}
  yaw_noise_rad: 3.14159
feasibility: {clearance_m: 1.15, max_path_m: 24.0}
