# baselines_guide.yaml with TD3's and DDPG's opt-in pre-tanh penalty (TD3Config.preactivation_penalty,
# docs/training.md): the actor loss adds 0.01 x mean(u^2) of the actor's pre-tanh output u, which
# keeps the tanh out of saturation, where its gradient vanishes (seed 2 of both collapsed to the
# corner (+1, -1) without it). A variant of the SB3-matched baselines, not a replacement: its rows
# are reported beside them. First trial (2026-12-24, TD3 seed 2, 75k): validation success 0.69 at
# 50k, 0.79 at 75k, where the plain run sat at 0.
#   uav-fusion-train --algo td3|ddpg --config trainer/configs/baselines_guide_penalty.yaml ...
algo: sac
sac: {gamma: 0.99, tau: 0.005, actor_lr: 3.0e-4, critic_lr: 3.0e-4, alpha_lr: 3.0e-4, init_alpha: 0.1,
      batch_size: 128, buffer_size: 500000, prioritized: false, per_lambda: 0.6, per_beta0: 0.4,
      per_eps: 1.0e-6, reward_scale: 0.05, hidden: [256, 256], grad_clip: 10.0, action_gain: 1.2,
      lidar_proximity: 0.1, lidar_clearance: 0.1}
td3: {gamma: 0.99, tau: 0.005, actor_lr: 3.0e-4, critic_lr: 3.0e-4, batch_size: 128,
      buffer_size: 500000, reward_scale: 0.05, hidden: [256, 256], grad_clip: 10.0, twin: true,
      policy_delay: 2, target_noise: 0.2, target_noise_clip: 0.5, explore_noise: 0.1,
      lidar_proximity: 0.1, lidar_clearance: 0.1, preactivation_penalty: 0.01}
ppo: {gamma: 0.99, gae_lambda: 0.95, lr: 3.0e-4, n_steps: 256, epochs: 10, minibatch_size: 64,
      clip_range: 0.2, vf_coef: 0.5, ent_coef: 0.0, max_grad_norm: 0.5, target_kl: 0.05,
      reward_scale: 0.05, hidden: [256, 256], lidar_proximity: 0.1, lidar_clearance: 0.1}
encoder: {samples: 20000, iterations: 800, batch_size: 64, lr: 1.0e-3, num_envs: 8,
          scenario: training_broad}
train:
  scenario: training_broad
  validation: [validation/forest, validation/baffles, validation/warehouse]
  validation_episodes: 48
  num_envs: 8
  total_steps: 300000     # as the shipped model and its seeds were trained
  learning_starts: 30000
  updates_per_step: 0.25
  eval_every: 25000
  eval_episodes: 96
  checkpoint_every: 25000
  log_every: 5000
  warmup_policy: oracle
  warmup_noise: 0.2
  sim_overrides:
    reward: {c_p: 0.5, c_diff: 1.0, heading_gated_by_speed: true, pre_collision_scale: 2.0,
             timeout_penalty: 0.0, c_time: 0.0, progress: geodesic}
    observation: {guide: {enabled: true, clearance_m: 1.05}}
