# SAC-P with the goal guide (observation.guide, docs/design.md "The goal guide"): the state's
# goal part [d, sin, cos] is read along a path planned on the LiDAR returns seen so far in the
# episode (unseen space free, inside the arena), not the straight line, and the reward's progress
# and heading terms follow the geodesic distance of the true layout, so that the reward points
# where the guide's bearing does. Otherwise sacp.yaml (below its header). Why: a reactive policy
# with a straight-line goal input has no way to know which opening of a wall leads on; the
# guide's pure-pursuit follower alone (scripts/guide_follower.py) flies 97 % of training_broad's
# seed-1 episodes. Clearance 1.05 m (d_coll + 0.05; the first run, sacp_guide_s0, had 1.15 m):
# chosen on the training families with the follower (training_broad / broad/walls / broad/rows
# seed 1: 98 / 99 / 92 % at 1.0 m, 97 / 99 / 95 % at 1.05, 93 / 97 / 88 % at 1.1): the binned
# returns sit up to half a 2.8 deg bin off the surface, and at 1.15 m they close 2.3 m gaps.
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
    observation: {guide: {enabled: true, clearance_m: 1.05}}
