#!/usr/bin/env bash
# Trains the paper's DRL baselines one after the other on the shipped SAC-P's task
# (trainer/configs/baselines_guide.yaml: sacp_guide.yaml's distribution, validation, reward, guide,
# warm-up, 300k budget and LiDAR inputs), seed $1 (default 0), each with the frozen depth encoder
# of SAC-P's run of the same seed (runs/sacp_guide_sS/encoder.pt), so that every method of a
# seed sees the same features. Each run resumes from its checkpoint when restarted.
# Usage: bash scripts/train_baselines.sh [SEED] [ALGO...]   (default ALGO: sac td3 ddpg ppo)
set -eo pipefail
cd "$(dirname "$0")/.."
source .catkin_ws/devel/setup.bash
seed=${1:-0}; shift || true
algos=${*:-sac td3 ddpg ppo}
enc=runs/sacp_guide_s${seed}/encoder.pt
for algo in $algos; do
  out=runs/${algo}_guide_s${seed}
  [[ -f $out/summary.json ]] && { echo "[baselines] $out done"; continue; }
  resume=(); [[ -f $out/checkpoint.pkl ]] && resume=(--resume)
  enc_arg=(); [[ -f $enc ]] && enc_arg=(--encoder "$enc")
  nice -n 10 .venv/bin/uav-fusion-train --algo "$algo" --config trainer/configs/baselines_guide.yaml \
    --seed "$seed" --out "$out" --quiet "${enc_arg[@]}" "${resume[@]}" >>"$out.log" 2>&1
  echo "[baselines] $(tail -1 "$out.log")"
done
