uav:
  mass_kg: 1.5
  radius_m: 0.3
  altitude_m: 1.5
  v_max_mps: 1.0
  w_max_radps: 1.0
  accel_max_mps2: 2.0
  yaw_accel_max_radps2: 4.0
  dt_s: 0.1
  steps_per_decision: 4
lidar:
  rings: 16
  elevation_min_deg: -15.0
  elevation_max_deg: 15.0
  azimuth_resolution_deg: 0.4
  range_min_m: 0.1
  range_max_m: 100.0
  noise_std_m: 0.03
  dropout_prob: 0.0
  mount:
    x_m: 0.0
    y_m: 0.0
    z_m: 0.1
    yaw_rad: 0.0
camera:
  width: 96
  height: 64
  hfov_deg: 87.0
  vfov_deg: 58.0
  range_min_m: 0.3
  range_max_m: 10.0
  noise_std_at_1m_m: 0.002
  mount:
    x_m: 0.1
    y_m: 0.0
    z_m: 0.0
    yaw_rad: 0.0
lidar_bins:
  num_bins: 128
  angle_min_rad: -3.141592653589793
  min_range_m: 0.1
  max_range_m: 10.0
  z_min_m: -0.5
  z_max_m: 0.5
  voxel_leaf_m: 0.0
depth:
  out_width: 64
  out_height: 64
  frames: 4
  max_range_m: 10.0
episode:
  max_decisions: 70
  goal_radius_m: 0.5
  d_coll_m: 1.0
  d_pre_m: 1.4
reward:
  c_d: 10.0
  c_p: 0.5
  c_diff: 1.0
  c_s: 0.5
  c_m: 1.0
  c_c: 1.0
  c_o: 1.0
  c_f: 1.0
  c_time: 0.0
  completion_reward: 200.0
  collision_penalty: 100.0
  pre_collision_scale: 2.0
  out_of_bounds_penalty: 100.0
  timeout_penalty: 0.0
  heading_gated_by_speed: true
  progress: geodesic
  geodesic_clearance_m: 0.8
observation:
  distance_max_m: 30.0
  lidar_frames: 1
  track_lags: []
  guide:
    enabled: true
    clearance_m: 1.05
