# The paper's figures as its text states them (../shared/reference/paper.txt, section 4.3; its
# tables are images, not text). Rates in %, ATS in decision steps, ASDT in s; [mean, SD], SD over
# the paper's three repeated evaluation runs (one trained model), not over training seeds.
# A value the text gives only as a difference from another is marked derived (~).
table5:   # DRL methods, missions 1-3
  mission_1:
    SAC-P: {SR: [81.23, 1.20], CR: [15.02, 1.01], OR: [1.02, 0.40], TR: [3.01, 0.49], ATS: [61.26, 0.35]}
    TD3: {SR: [78.07, 1.78]}
  mission_2:
    SAC-P: {SR: [77.15, 1.28], CR: [18.04, 1.02], OR: [2.01, 0.48], TR: [3.05, 0.41], ATS: [66.33, 0.42]}
    TD3: {SR: ["~67.2", null]}      # "exceeding TD3 by ~10 percentage points"
    DDPG: {CR: [34.12, 1.48]}
    PPO: {CR: [37.18, 1.59]}
  mission_3:
    SAC-P: {SR: [76.13, 1.26], CR: [17.07, 1.03], OR: [2.02, 0.47], TR: [5.04, 0.48], ATS: [66.22, 0.40]}
    TD3: {SR: ["~70.1", null]}      # "a 6.02 percentage point margin over TD3"
    DDPG: {CR: [32.10, 1.37]}
    PPO: {CR: [38.07, 1.54]}
table6:   # non-DRL baselines, missions 1-3
  mission_1:
    APF: {SR: [72.15, 1.65], CR: [22.08, 1.28], ATS: ["~65.4", null]}   # SAC-P + 4.09 steps
    DWA: {SR: [70.14, 1.58], CR: [23.06, 1.25], ATS: ["~66.8", null]}   # SAC-P + 5.50 steps
  mission_2:
    APF: {SR: [66.10, 1.50], ATS: ["~68.1", null]}                       # SAC-P + 1.72 steps
    DWA: {SR: [67.12, 1.46], ATS: ["~67.9", null]}                       # SAC-P + 1.61 steps
  mission_3:
    APF: {SR: [68.08, 1.49], CR: [24.04, 1.26], OR: [2.01, 0.46], ATS: ["~68.9", null]}
    DWA: {SR: [66.05, 1.44], CR: [24.06, 1.27], ATS: ["~69.6", null]}
table7:   # generalization scenario 1 (sparse, homogeneous)
  generalization_1:
    SAC-P: {SR: [79.12, 1.85], CR: [17.06, 1.42], OR: [2.01, 0.45], TR: [2.04, 0.47]}
table8:   # generalization scenario 2 (dense, heterogeneous)
  generalization_2:
    SAC-P: {SR: [72.08, 2.14], CR: [22.04, 1.68], OR: [2.02, 0.48], TR: [4.01, 0.52]}
table9:   # sensor configurations, SAC-P, mission 1
  mission_1:
    fusion: {SR: [81.23, 1.20], CR: [15.02, 1.01], OR: [1.02, 0.40], TR: [3.01, 0.49], ATS: [61.26, 0.35], ASDT_ms: [43, 2]}
    depth: {SR: [68.15, 1.65], ATS: ["~64.2", null], ASDT_ms: [31, 2]}    # fusion - 2.89 steps
    lidar: {SR: [72.14, 1.58], ATS: ["~63.2", null], ASDT_ms: [29, 2]}    # fusion - 1.89 steps
convergence:   # environment steps to convergence, SAC-P on a GPU
  SAC-P: 160000
