# SAC (the paper's baseline: SAC-P without prioritisation; paper Table 4 where the text gives values; the rest chosen for a 2-core CPU, see
# docs/training.md). Every key maps to a dataclass field in uav_fusion_nav_trainer.
algo: sac
sac:
  gamma: 0.99
  tau: 0.005
  actor_lr: 3.0e-4
  critic_lr: 3.0e-4
  alpha_lr: 3.0e-4
  init_alpha: 0.1
  batch_size: 128
  buffer_size: 200000
  prioritized: false   # uniform replay: the SAC baseline
  per_lambda: 0.6
  per_beta0: 0.4
  per_eps: 1.0e-6
  reward_scale: 0.05
  hidden: [256, 256]
  grad_clip: 10.0
encoder:                 # self-supervised pre-training of the depth CNN, then frozen
  samples: 20000
  iterations: 800        # ~0.35 s each at batch 64 on one core: about 5 min
  batch_size: 64
  lr: 1.0e-3
  num_envs: 8
  scenario: training
train:
  scenario: training
  num_envs: 8
  total_steps: 100000    # environment transitions (all envs together)
  learning_starts: 4000  # uniform random actions before the first update
  updates_per_step: 0.25 # gradient updates per environment transition (60 ms each at batch 128)
  eval_every: 10000      # transitions between evaluations
  eval_episodes: 64      # held-out training-distribution episodes (a disjoint seed)
  checkpoint_every: 20000
  log_every: 2000
  warmup_forward: true   # warm-up flies forward, so early episodes reach the obstacles and the goal
  sim_overrides: {reward: {heading_gated_by_speed: true}}  # the reward SAC-P trains on
