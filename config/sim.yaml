# Simulator parameters (units in the names). Read by the sim nodelet (as ROS parameters) and by
# the Python bindings (as this file): one core parser, uav_fusion_nav::parseSimConfig. Unknown keys
# are errors. See docs/simulator.md.
uav:
  mass_kg: 1.5
  radius_m: 0.3               # collision sphere (ODE contact ends the episode)
  altitude_m: 1.5             # constant flight altitude above the ground
  v_max_mps: 1.0              # paper eq. 2: |v| <= 1 m/s
  w_max_radps: 1.0            # paper eq. 2: |w| <= 1 rad/s
  accel_max_mps2: 2.0         # low-level controller limits
  yaw_accel_max_radps2: 4.0
  dt_s: 0.1                   # physics step (paper's dt)
  steps_per_decision: 4       # one action held for 0.4 s (makes T_max = 70 and ATS ~ 61 consistent)
  velocity_lag_s: 0.0         # s, first-order lag of the velocity loop (0: none)
  command_delay_s: 0.0        # s, a command takes effect this late (rounded to dt_s; 0: none)
lidar:                        # VLP-16-like
  rings: 16
  elevation_min_deg: -15.0
  elevation_max_deg: 15.0
  azimuth_resolution_deg: 0.4 # VLP-16 does 0.1-0.4; 0.4 still hits a 0.05 m pole at 8 m (0.72 deg wide)
  range_min_m: 0.1
  range_max_m: 100.0
  noise_std_m: 0.03
  noise_std_per_m: 0.0        # m of noise std per m of range (std = noise_std_m + this r + next r^2)
  noise_std_per_m2: 0.0       # 1/m
  dropout_prob: 0.0
  latency_s: 0.0              # s, a scan shows the world this long before the decision (0: none)
  mount: {x_m: 0.0, y_m: 0.0, z_m: 0.1, yaw_rad: 0.0}
camera:                       # D435-like depth
  width: 96
  height: 64
  hfov_deg: 87.0
  vfov_deg: 58.0
  range_min_m: 0.3
  range_max_m: 10.0
  noise_std_at_1m_m: 0.002   # m at 1 m; the std grows with depth squared (D435: ~0.01 at 1 m)
  latency_s: 0.0              # s, an image shows the world this long before the decision
  mount: {x_m: 0.1, y_m: 0.0, z_m: 0.0, yaw_rad: 0.0}
lidar_bins:                   # scan_128, in base_link
  num_bins: 128
  angle_min_rad: -3.141592653589793
  min_range_m: 0.1
  max_range_m: 10.0
  z_min_m: -0.5
  z_max_m: 0.5
  voxel_leaf_m: 0.0           # the sim's rays are already distinct; the nodelet default is 0.05
depth:
  out_width: 64
  out_height: 64
  frames: 4
  max_range_m: 10.0
episode:
  max_decisions: 70           # T_max
  goal_radius_m: 0.5
  d_coll_m: 1.0
  d_pre_m: 1.4
  collision_rule: truth       # truth: ODE contact or true clearance < d_coll_m at any physics step;
                              # lidar_min (the paper's): the noisy LiDAR minimum at a decision's end
reward:                       # paper Table 3
  c_d: 10.0
  c_p: 2.0
  c_diff: 5.0
  c_s: 0.5
  c_m: 1.0
  c_c: 1.0
  c_o: 1.0
  c_f: 1.0
  c_time: 0.01
  completion_reward: 200.0
  collision_penalty: 100.0
  pre_collision_scale: 50.0
  out_of_bounds_penalty: 100.0
  timeout_penalty: 100.0
  heading_gated_by_speed: false   # ours, not the paper's: heading term x max(v, 0)/v_max
  progress: euclidean             # the paper's; geodesic (ours): distance and heading terms along the
                                  # shortest free path around the true obstacles (training-only)
  geodesic_clearance_m: 0.8       # m, the geodesic field keeps this far from obstacles (< d_coll_m)
observation:
  distance_max_m: 30.0
  lidar_frames: 1             # scans in the LiDAR observation, oldest first, one per decision (1-16;
                              # 1 = the paper's: the latest scan only); the manifest records it
  track_lags: []              # decisions: the state also holds where the UAV was that many decisions
                              # ago, in its body frame, 2 floats each (at most 8 lags, increasing,
                              # 1-64; [] = the paper's 5-vector); the manifest records it
  guide:                      # the goal guide (docs/simulator.md): the state's d and bearing read
                              # along a path planned on the LiDAR returns seen so far in the episode
                              # instead of the straight line; the manifest records it
    enabled: false            # false = the straight line (the paper's)
    resolution_m: 0.15        # m per cell of the perceived map
    clearance_m: 1.05         # m the path keeps from returns (d_coll + 0.05)
    preferred_clearance_m: 1.6  # m: closer costs extra (keeps mid-gap)
    clearance_weight: 2.0     # path-cost weight of a clearance shortfall
    boundary_margin_m: 0.5    # m the path keeps inside the arena (the nodelets' geofence)
    lookahead_m: 1.0          # m along the path to the point whose bearing the state reads
wind:                         # default off (docs/simulator.md, "Disturbances")
  mean_mps: 0.0               # m/s, mean wind speed; its direction is drawn per episode
  gust_std_mps: 0.0           # m/s, Ornstein-Uhlenbeck gusts' standard deviation per axis
  gust_time_s: 2.0            # s, the gusts' correlation time
  drag_kg_s: 0.3              # kg/s, force on the body per m/s of wind
  rejection_time_s: 0.5       # s, time constant with which the velocity loop cancels the push
odometry:                     # drift of the stack's odometry from the truth; default off
  position_walk_m_sqrt_s: 0.0 # m/sqrt(s), random-walk intensity per horizontal axis
  yaw_walk_rad_sqrt_s: 0.0    # rad/sqrt(s)
  correlation_time_s: 0.0     # s, 0 = a random walk; else Gauss-Markov (PX4's GPS model: 60)
