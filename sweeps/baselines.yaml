# scripts/train_baselines.sh as a grid: the paper's DRL baselines, each trained with the frozen
# depth encoder of the shipped SAC-P run when it is there (every method sees the same features;
# without it each run pre-trains its own, as the script does). One cell per (algorithm, seed).
#
#   uav-fusion-sweep sweeps/baselines.yaml                                # seed 0, four methods
#   uav-fusion-sweep sweeps/baselines.yaml --set seeds=0,1,2 --set algos=td3,sac
#
# Each cell is `uav-fusion-train --algo A --seed S --out runs/A_sS --quiet [--encoder E]`, with
# --resume added where a checkpoint exists, its output in runs/A_sS.log, like the script's.
workdir: ..                      # the repository root, where the script runs
vars:
  algos: [ppo, td3, ddpg, sac]
  seeds: [0]
  encoder: runs/sacp_gated_s0/encoder.pt
defaults:
  num_cpus: 1                    # 8 envs and one BLAS thread: one core per run
  nice: 10                       # as the script's nice -n 10
cells:
  - name: "train/{algo}_s{seed}"
    kind: train
    grid: {algo: algos, seed: seeds}
    args:
      algo: "{algo}"
      seed: "{seed}"
      out: "runs/{algo}_s{seed}"
      quiet: true
      encoder: "{encoder}"
    if_exists: [encoder]         # --encoder only when the file is there, as in the script
