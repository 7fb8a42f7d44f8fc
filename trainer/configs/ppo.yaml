# PPO (paper baseline): same networks, frozen depth features, envs and reward as SAC-P
# (trainer/configs/sacp.yaml); Stable-Baselines3's PPO defaults where they apply.
# On-policy, so it gets twice SAC-P's environment steps (its updates cost far less per step).
algo: ppo
ppo:
  gamma: 0.99
  gae_lambda: 0.95
  lr: 3.0e-4             # SB3 default; 1e-4 with target_kl 0.02 (runs/ppo_v2_s0) did no better (docs/training.md)
  n_steps: 256           # decisions per env per rollout: 2048 transitions with 8 envs
  epochs: 10
  minibatch_size: 64     # SB3 default (was 256)
  clip_range: 0.2
  vf_coef: 0.5
  ent_coef: 0.0
  max_grad_norm: 0.5
  target_kl: 0.05        # the update stops at the first minibatch over 1.5 x this (SB3)
  reward_scale: 0.05
  hidden: [256, 256]
encoder: {samples: 20000, iterations: 800, batch_size: 64, lr: 1.0e-3, num_envs: 8, scenario: training}
train:
  scenario: training
  num_envs: 8
  total_steps: 200000
  eval_every: 20000
  eval_episodes: 64
  checkpoint_every: 20480
  log_every: 2048
  sim_overrides: {reward: {heading_gated_by_speed: true}}
