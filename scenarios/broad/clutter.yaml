# Broad training family: random clutter from sparse to denser than generalization 2, gaps down to
# the feasible limit (2 d_coll + 0.3 m), a third of the obstacles on or near the straight line to
# the goal; cylinders (thin poles to wide pillars) and boxes of any aspect; heights from just above
# flight altitude (1.5 m) to 7 m. Start and goal anywhere, any yaw; walled arena.
description: 4-22 mixed obstacles, gaps >= 2.3 m, a third on the start-goal line, walled arena
arena: {x_min: -12.0, x_max: 12.0, y_min: -6.5, y_max: 6.5}
arena_walls: {thickness_m: 0.2, height_m: 5.0}
random_obstacles:
  count: [4, 22]
  region: {x_min: -11.0, x_max: 11.0, y_min: -5.5, y_max: 5.5}
  shapes:
    - {shape: cylinder, weight: 1.0, radius_m: [0.05, 0.15], height_m: [1.6, 7.0]}
    - {shape: cylinder, weight: 2.0, radius_m: [0.15, 0.9], height_m: [1.6, 7.0]}
    - {shape: box, weight: 1.0, square: true, size_x_m: [0.4, 1.6], yaw_rad: [-3.14159, 3.14159], height_m: [1.6, 7.0]}
    - {shape: box, weight: 1.5, size_x_m: [0.3, 0.9], size_y_m: [1.0, 3.5], yaw_rad: [-3.14159, 3.14159], height_m: [1.6, 7.0]}
  min_gap_m: 2.3
  clearance_m: 1.6
  on_path_fraction: 0.35
  on_path_offset_m: [0.0, 1.2]
start_goal:
  anywhere: {margin_m: 1.5, distance_m: [6.0, 22.0]}
  yaw_noise_rad: 3.14159
feasibility: {clearance_m: 1.15, max_path_m: 24.0}
