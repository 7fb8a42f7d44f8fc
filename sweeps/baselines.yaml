# scripts/train_baselines.sh as a grid: the paper's DRL baselines on the shipped SAC-P's task
# (trainer/configs/baselines_guide.yaml), each trained with the frozen depth encoder of SAC-P's run
# of the same seed when it is there (every method of a seed sees the same features; without it
# each run pre-trains its own, as the script does). One cell per (algorithm, seed).
#
#   uav-fusion-sweep sweeps/baselines.yaml                                # seed 0, four methods
#   uav-fusion-sweep sweeps/baselines.yaml --set seeds=0,1,2 --set algos=td3,sac
#
# Each cell is `uav-fusion-train --algo A --config trainer/configs/baselines_guide.yaml --seed S
# --out runs/A_guide_sS --quiet [--encoder E]`, with --resume added where a checkpoint exists, its
# output in runs/A_guide_sS.log, like the script's.
workdir: ..                      # the repository root, where the script runs
vars:
  algos: [sac, td3, ddpg, ppo]
  seeds: [0]
defaults:
  num_cpus: 1                    # 8 envs and one BLAS thread: one core per run
  nice: 10                       # as the script's nice -n 10
cells:
  - name: "train/{algo}_guide_s{seed}"
    kind: train
    grid: {algo: algos, seed: seeds}
    args:
      algo: "{algo}"
      config: trainer/configs/baselines_guide.yaml
      seed: "{seed}"
      out: "runs/{algo}_guide_s{seed}"
      quiet: true
      encoder: "runs/sacp_guide_s{seed}/encoder.pt"
    if_exists: [encoder]         # --encoder only when the file is there, as in the script
