# SAC-P depth-only, the sensor ablation's (paper Table 9) depth camera row: sacp_guide.yaml with
# the goal guide off, since the guide plans its path on the LiDAR returns (a depth-only agent with
# it would read the LiDAR through its goal input; the trainer refuses that combination). Train
# with --sensors depth. Everything else equals sacp_guide.yaml (by test, test_baselines.py): the
# geodesic progress reward still uses the true layout, a training-time signal only.
algo: sacp
sac: {gamma: 0.99, tau: 0.005, actor_lr: 3.0e-4, critic_lr: 3.0e-4, alpha_lr: 3.0e-4, init_alpha: 0.1,
      batch_size: 128, buffer_size: 500000, prioritized: true, per_lambda: 0.6, per_beta0: 0.4,
      per_eps: 1.0e-6, reward_scale: 0.05, hidden: [256, 256], grad_clip: 10.0, action_gain: 1.2,
      lidar_proximity: 0.1, lidar_clearance: 0.1}
encoder: {samples: 20000, iterations: 800, batch_size: 64, lr: 1.0e-3, num_envs: 8,
          scenario: training_broad}
train:
  scenario: training_broad
  validation: [validation/forest, validation/baffles, validation/warehouse]
  validation_episodes: 48
  num_envs: 8
  total_steps: 300000     # as the shipped model and its seeds were trained
  learning_starts: 30000   # transitions of oracle demonstrations before the first update
  updates_per_step: 0.25
  eval_every: 25000
  eval_episodes: 96
  checkpoint_every: 25000
  log_every: 5000
  warmup_policy: oracle     # warm-up = the feasibility oracle + noise (uniform: random actions)
  warmup_noise: 0.2
  sim_overrides:
    reward: {c_p: 0.5, c_diff: 1.0, heading_gated_by_speed: true, pre_collision_scale: 2.0,
             timeout_penalty: 0.0, c_time: 0.0, progress: geodesic}
    observation: {guide: {enabled: false, clearance_m: 1.05}}   # no LiDAR, no guide
