# Validation family (never trained on): two or three baffle walls across the route, one opening
# each, no clutter: a zig-zag, walled arena.
description: 2-3 baffle walls with one opening each, walled arena
arena: {x_min: -12.0, x_max: 12.0, y_min: -6.5, y_max: 6.5}
arena_walls: {thickness_m: 0.2, height_m: 5.0}
walls:
  - {count: [2, 3], orientation: across, position: [0.2, 0.8], angle_jitter_rad: [0.0, 0.3],
     length_m: 30.0, thickness_m: [0.2, 0.3], height_m: [3.0, 5.0], openings: [1, 1],
     opening_m: [2.6, 3.5]}
start_goal:
  anywhere: {margin_m: 1.5, distance_m: [12.0, 22.0]}
  yaw_noise_rad: 3.14159
feasibility: {clearance_m: 1.15, max_path_m: 24.0}
