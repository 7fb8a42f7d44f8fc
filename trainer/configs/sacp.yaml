# SAC-P, the navigator config (docs/training.md): trained on the broad distribution
# (scenarios/training_broad.yaml), model selection on held-out validation families, and a reward
# whose every term is stationary and in which a feasible gap is worth passing. Departures from
# the paper's SAC-P, each an ablation against it (docs/design.md):
#   reward: pre-collision scale 2 (paper 50: -36..-50 per decision in a 2.8 m gap outweighs any
#     progress), no timeout penalty and no -c_time*t term (the time limit is invisible to the
#     state; a timeout is a truncation that bootstraps), forward term 0.5 and heading term 1
#     gated by forward speed (paper 2 and 5: per-step bonuses that pay for dawdling);
#   action_gain 1.2: the action is clamp(1.2 tanh(u), -1, 1), so full speed costs no entropy;
#   depth features standardised (baked into the exported encoder);
#   lidar_proximity 0.1: the LiDAR branch also reads min(1, 0.1 / range) per bin (1 m -> 1), so
#     the 1 m collision distance is not a 2 % difference of the linear input;
#   500k-transition replay (paper-sized runs here were 200k);
#   the 30k warm-up transitions are the feasibility oracle's commands plus noise (demonstrations
#   in the replay buffer) instead of uniform random actions.
# The paper's SAC-P (its reward, its training distribution): sacp_paper_reward.yaml; the
# previously shipped config (narrow distribution, speed-gated heading): sacp_narrow.yaml.
# And the LiDAR free-travel channel (sac.lidar_clearance 0.1): the LiDAR branch also reads each
# bin's free travel for the 1 m collision disc (networks.free_travel), so a thin pole closes every
# ray passing within 1 m of it and a gap under 2 m closes. Chosen because all 12 collisions of the
# previous model in 60 validation/forest episodes were with poles of radius 0.05-0.15 m; without
# it: sacp_prox.yaml.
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
