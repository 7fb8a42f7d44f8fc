# TD3 (paper baseline): same networks, frozen depth features, envs, reward and budget as SAC-P
# (trainer/configs/sacp.yaml); uniform replay. Values from Fujimoto et al. 2018
# where they apply, the rest as SAC-P's. Every key maps to a dataclass field (td3.py).
algo: td3
td3:
  gamma: 0.99
  tau: 0.005
  actor_lr: 3.0e-4
  critic_lr: 3.0e-4
  batch_size: 128
  buffer_size: 200000
  reward_scale: 0.05
  hidden: [256, 256]
  grad_clip: 10.0
  twin: true
  policy_delay: 2        # critic updates per actor and target update
  target_noise: 0.2      # target policy smoothing, SD on [-1, 1] actions
  target_noise_clip: 0.5
  explore_noise: 0.1     # Gaussian exploration noise, SD on [-1, 1] actions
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
