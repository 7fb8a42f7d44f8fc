# What docs/results.md shows: read by `uav-fusion-results` (scripts/reproduce_results.sh).
# Paths are relative to this file. Method names are the labels in the episode logs (the harness's
# --methods NAME=DIR); one per training seed.
paper: paper.yaml
template: results.md.in
episodes: ["eval/*.jsonl.gz"]
timings: ["eval/*.timings.json.gz"]
models:
  SAC-P: [SACP_S0, SACP_S1, SACP_S2]          # trainer/configs/sacp_guide.yaml (fusion, the shipped config)
  SAC: [SAC_S0, SAC_S1, SAC_S2]               # trainer/configs/baselines_guide.yaml, --algo sac
  TD3: [TD3_S0, TD3_S1, TD3_S2]
  DDPG: [DDPG_S0, DDPG_S1, DDPG_S2]
  PPO: [PPO_S0, PPO_S1, PPO_S2]
  TD3 + pre-tanh penalty: [TD3PEN_S0, TD3PEN_S1, TD3PEN_S2]   # baselines_guide_penalty.yaml --algo td3 (opt-in variant, not SB3's)
  DDPG + pre-tanh penalty: [DDPGPEN_S0, DDPGPEN_S1, DDPGPEN_S2]   # baselines_guide_penalty.yaml --algo ddpg
  PPO 600k: [PPO600_S0]    # 600,000 transitions (on-policy: the issue allows more); seed 0 = PPO_S0's run resumed
  SAC-P depth-only: [SACP_DEPTH_S0, SACP_DEPTH_S1, SACP_DEPTH_S2]   # sacp_guide.yaml --sensors depth
  SAC-P LiDAR-only: [SACP_LIDAR_S0, SACP_LIDAR_S1, SACP_LIDAR_S2]   # sacp_guide.yaml --sensors lidar
  SAC-P seed 0: [SACP_S0]                      # the shipped models/sacp_fusion
  SAC-P compact CNN: [SACP_COMPACT_S0]         # models/sacp_fusion_compact: its depth CNN distilled (uav-fusion-distill)
  APF: [APF]                                  # config/planners.yaml (no training)
  DWA: [DWA]
  oracle: [Oracle]                            # A* on the true map: the feasibility ceiling
untrained: [APF, DWA, oracle]          # no training: the "training seeds" column reads "—"
tables:
  drl: [SAC-P, SAC, TD3, DDPG, PPO, PPO 600k, TD3 + pre-tanh penalty, DDPG + pre-tanh penalty]
  classical: [SAC-P, APF, DWA, oracle]
  sensors: {SAC-P depth-only: depth, SAC-P LiDAR-only: lidar, SAC-P: fusion}
  families: [forest, baffles, warehouse, training_broad]
  ros: [SAC-P, SAC-P compact CNN, APF, DWA]
  compact: [SAC-P seed 0, SAC-P compact CNN]   # the distilled model beside its teacher, episode for episode
  ros_scenarios: [mission_1, mission_2, mission_3, generalization_1, generalization_2,
                  forest, baffles, warehouse]
training:
  SAC-P: [training/sacp_guide_s0, training/sacp_guide_s1, training/sacp_guide_s2]
  SAC: [training/sac_guide_s0, training/sac_guide_s1, training/sac_guide_s2]
  TD3: [training/td3_guide_s0, training/td3_guide_s1, training/td3_guide_s2]
  DDPG: [training/ddpg_guide_s0, training/ddpg_guide_s1, training/ddpg_guide_s2]
  PPO: [training/ppo_guide_s0, training/ppo_guide_s1, training/ppo_guide_s2]
  PPO 600k: [training/ppo_guide600_s0]
  TD3 + pre-tanh penalty: [training/td3pen_s0, training/td3pen_s1, training/td3pen_s2]
  DDPG + pre-tanh penalty: [training/ddpgpen_s0, training/ddpgpen_s1, training/ddpgpen_s2]
  SAC-P depth-only: [training/sacp_depth_s0, training/sacp_depth_s1, training/sacp_depth_s2]
  SAC-P LiDAR-only: [training/sacp_lidar_s0, training/sacp_lidar_s1, training/sacp_lidar_s2]
