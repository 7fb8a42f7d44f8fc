# Mission 1 (paper section 4.3): the paper's ten fixed obstacles, start [-11.0, 0.0] -> goal [11.0, 0.0].
# Episodes differ by start/goal jitter, start yaw and sensor noise.
description: paper mission 1, fixed obstacles
arena: {x_min: -12.0, x_max: 12.0, y_min: -6.5, y_max: 6.5}
arena_height_m: 15.0
obstacles:
  - {shape: cylinder, x_m: 4.0, y_m: 4.0, radius_m: 0.5, height_m: 5.0}
  - {shape: cylinder, x_m: 7.5, y_m: 2.0, radius_m: 0.5, height_m: 5.0}
  - {shape: box, x_m: -4.0, y_m: -5.0, size_x_m: 1.0, size_y_m: 1.0, height_m: 5.0}
  - {shape: cylinder, x_m: 2.0, y_m: 0.5, radius_m: 0.5, height_m: 5.0}
  - {shape: box, x_m: -7.0, y_m: 3.0, size_x_m: 1.0, size_y_m: 1.0, height_m: 5.0}
  - {shape: cylinder, x_m: 3.0, y_m: -4.0, radius_m: 0.5, height_m: 5.0}
  - {shape: cylinder, x_m: -3.0, y_m: 0.5, radius_m: 0.5, height_m: 5.0}
  - {shape: box, x_m: -2.0, y_m: 4.5, size_x_m: 1.0, size_y_m: 1.0, height_m: 5.0}
  - {shape: cylinder, x_m: -7.0, y_m: -2.0, radius_m: 0.5, height_m: 5.0}
  - {shape: box, x_m: 8.0, y_m: -3.0, size_x_m: 1.0, size_y_m: 1.0, height_m: 5.0}
start_goal:
  pairs:
    - {start: [-11.0, 0.0], goal: [11.0, 0.0]}
  start_jitter_m: 0.3
  goal_jitter_m: 0.3
  yaw_noise_rad: 0.2
