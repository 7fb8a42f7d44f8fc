# SAC-P with one change to the paper's reward: the heading term pays only while flying forward
# (reward.heading_gated_by_speed), which removes the hover-in-place local optimum (docs/design.md).
algo: sacp
sac: {gamma: 0.99, tau: 0.005, actor_lr: 3.0e-4, critic_lr: 3.0e-4, alpha_lr: 3.0e-4, init_alpha: 0.1,
      batch_size: 128, buffer_size: 200000, prioritized: true, per_lambda: 0.6, per_beta0: 0.4,
      per_eps: 1.0e-6, reward_scale: 0.05, hidden: [256, 256], grad_clip: 10.0}
encoder: {samples: 20000, iterations: 800, batch_size: 64, lr: 1.0e-3, num_envs: 8, scenario: training}
train:
  scenario: training
  num_envs: 8
  total_steps: 100000
  learning_starts: 4000
  updates_per_step: 0.25
  eval_every: 10000
  eval_episodes: 64
  checkpoint_every: 20000
  log_every: 2000
  warmup_forward: true
  sim_overrides: {reward: {heading_gated_by_speed: true}}
