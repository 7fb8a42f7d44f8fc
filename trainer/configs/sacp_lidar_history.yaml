# sacp_walls_clutter_fwd.yaml with a LiDAR history: the policy sees its last 3 scans (one per
# 0.4 s decision, oldest first; observation.lidar_frames, sim_overrides below), each with its own
# free-travel and proximity channels, read by one linear layer (networks.LidarEncoder frames).
# Why: validation/baffles fails by timeouts, and the timed-out episodes stall, dithering in front
# of a wall whose opening is to the side; a reactive policy sees no motion history (whether the
# last turn opened the view or closed it), so it can undo each turn with the next. The depth
# stack already carries 4 frames; the LiDAR branch, which sees the side openings, did not.
# Everything else, the pre-trained depth encoder included (its input is unchanged), is
# sacp_walls_clutter_fwd.yaml. Ablation of the observation (docs/design.md, LiDAR history).
algo: sacp
sac: {gamma: 0.99, tau: 0.005, actor_lr: 3.0e-4, critic_lr: 3.0e-4, alpha_lr: 3.0e-4, init_alpha: 0.1,
      batch_size: 128, buffer_size: 500000, prioritized: true, per_lambda: 0.6, per_beta0: 0.4,
      per_eps: 1.0e-6, reward_scale: 0.05, hidden: [256, 256], grad_clip: 10.0, action_gain: 1.2,
      lidar_proximity: 0.1, lidar_clearance: 0.1, forward_only: true}
encoder: {samples: 20000, iterations: 800, batch_size: 64, lr: 1.0e-3, num_envs: 8,
          scenario: training_broad}
train:
  scenario: training_walls_clutter
  validation: [validation/forest, validation/baffles, validation/warehouse]
  validation_episodes: 48
  num_envs: 8
  total_steps: 400000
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
             timeout_penalty: 0.0, c_time: 0.0}
    observation: {lidar_frames: 3}
