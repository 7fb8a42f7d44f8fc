#!/usr/bin/env bash
# Trains the paper's DRL baselines one after the other (seed $1, default 0) with the same frozen
# depth encoder as the shipped SAC-P run, so that every method sees the same features. Each run
# resumes from its checkpoint when restarted. Usage: bash scripts/train_baselines.sh [SEED] [ALGO...]
set -eo pipefail
cd "$(dirname "$0")/.."
source .catkin_ws/devel/setup.bash
seed=${1:-0}; shift || true
algos=${*:-ppo td3 ddpg sac}
enc=${UFN_ENCODER:-runs/sacp_gated_s0/encoder.pt}
for algo in $algos; do
  out=runs/${algo}_s${seed}
  [[ -f $out/summary.json ]] && { echo "[baselines] $out done"; continue; }
  resume=(); [[ -f $out/checkpoint.pkl ]] && resume=(--resume)
  enc_arg=(); [[ -f $enc ]] && enc_arg=(--encoder "$enc")
  nice -n 10 .venv/bin/uav-fusion-train --algo "$algo" --seed "$seed" --out "$out" --quiet \
    "${enc_arg[@]}" "${resume[@]}" >>"$out.log" 2>&1
  echo "[baselines] $(tail -1 "$out.log")"
done
