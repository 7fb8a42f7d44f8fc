# sacp.yaml with a track memory in the state: where the UAV was 2, 4, 8, 16 and 32 decisions ago
# (0.8-12.8 s), in its current body frame, two floats per lag (observation.track_lags,
# sim_overrides below; core StateVector, docs/simulator.md).
# Why: validation/baffles fails by timeouts, stalls a median 11 m from the goal in front of a
# baffle whose opening lies far off the straight line (docs/training.md, "Where baffles fails").
# A reactive policy cannot tell a first approach to a wall from its fifth; the LiDAR history
# (1.2 s of scans) was too short a memory to help. The track tells the policy where it has been,
# so it can learn to leave a pocket it has already flown. Everything else, the reward, the
# distribution and the pre-trained depth encoder (its input is unchanged), is sacp.yaml.
# Ablation of the observation (docs/design.md, Track memory). Measured (seed 0, 3 x 100): behind
# sacp.yaml seed 0 on baffles (64.7 against 77.0 %) and mission_2 (91.3 against 99.7 %); not shipped.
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
    observation: {track_lags: [2, 4, 8, 16, 32]}
