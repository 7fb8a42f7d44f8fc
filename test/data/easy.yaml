# An easy scenario for the planner rostests: one cylinder just off the straight line, 10 m apart.
description: test scenario, one obstacle near the straight line
arena: {x_min: -7.0, x_max: 7.0, y_min: -5.0, y_max: 5.0}
arena_height_m: 10.0
obstacles:
  - {shape: cylinder, x_m: 0.0, y_m: 0.4, radius_m: 0.5, height_m: 5.0}
start_goal:
  pairs:
    - {start: [-5.0, 0.0], goal: [5.0, 0.0]}
  start_jitter_m: 0.2
  goal_jitter_m: 0.2
  yaw_noise_rad: 0.2
