# A small dynamic scenario for the tests: a pole crossing the start-goal line 6 m ahead, and two
# walkers on random waypoints behind the start.
name: dynamic_test
arena: {x_min: -12, x_max: 12, y_min: -6.5, y_max: 6.5}
start_goal:
  pairs: [{start: [-6, 0], goal: [6, 0]}]
moving_obstacles:
  - motion: crossing
    count: [1, 1]
    speed_mps: 0.8
    position: 0.5
    span_m: 6.0
    clearance_m: 0.0
    shapes: [{shape: cylinder, radius_m: 0.4, height_m: 5.0}]
  - motion: waypoints
    count: [2, 2]
    speed_mps: [0.5, 1.0]
    region: {x_min: -11, x_max: -8, y_min: -6, y_max: 6}
    clearance_m: 0.5
