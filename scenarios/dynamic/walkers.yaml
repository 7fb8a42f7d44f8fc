# Dynamic evaluation family (never trained or tuned on): 4-10 walkers on random waypoints over the
# middle of the arena at 0.2-1.5 m/s (a new speed per leg), among a sparse static layout with a
# static path.
description: 4-10 random walkers at 0.2-1.5 m/s
arena: {x_min: -12.0, x_max: 12.0, y_min: -6.5, y_max: 6.5}
arena_height_m: 15.0
random_obstacles:            # sparse static layout (generalization_1-like)
  count: [6, 10]
  region: {x_min: -8.5, x_max: 8.5, y_min: -6.0, y_max: 6.0}
  shapes:
    - {shape: cylinder, weight: 1.0, radius_m: [0.3, 0.6], height_m: [3.0, 6.0]}
    - {shape: box, weight: 1.0, square: true, size_x_m: [0.6, 1.2], yaw_rad: [-3.14159, 3.14159], height_m: [3.0, 6.0]}
  min_gap_m: 2.5
  clearance_m: 2.0
start_goal:
  start_region: {x_min: -11.0, x_max: -10.0, y_min: -4.0, y_max: 4.0}
  goal_region: {x_min: 10.0, x_max: 11.0, y_min: -4.0, y_max: 4.0}
  yaw_noise_rad: 0.2
feasibility: {clearance_m: 1.15, max_path_m: 30.0}
moving_obstacles:
  - motion: waypoints
    count: [4, 10]
    speed_mps: [0.2, 1.5]
    region: {x_min: -8.0, x_max: 8.0, y_min: -6.0, y_max: 6.0}
    clearance_m: 2.5
