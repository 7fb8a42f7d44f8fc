#!/usr/bin/env bash
# Regenerates docs/results.md (the paper's Tables 5-9 beside ours) and docs/results/convergence.png
# from the logs kept in docs/results/data/ (seconds):
#
#   bash scripts/reproduce_results.sh
#
# From scratch: retrains every model docs/results/data/results.yaml names, one run at a time
# (SAC-P fusion, depth-only and LiDAR-only, SAC, TD3, DDPG, PPO, TD3 and DDPG with the pre-tanh
# penalty; seeds 0 1 2; about 25-40 min per run on two CPU cores, a restarted run resumes from its
# checkpoint and a finished one is skipped), exports each (--best), distils SAC-P seed 0's depth
# CNN (models/sacp_fusion_compact's recipe), evaluates each on the protocol (missions 1-3,
# generalization 1-2, our families, training_broad: evaluation seeds 0 1 2 x 100 episodes
# in-process; SAC-P, its compact CNN, APF and DWA also through the ROS stack with the safety
# filter), copies the logs into docs/results/data/ and regenerates the document:
#
#   bash scripts/reproduce_results.sh --retrain [SEED...]        # default seeds: 0 1 2
#   ONLY="sac td3" bash scripts/reproduce_results.sh --retrain 0  # some methods (and classical)
#
# Runs go to runs/ (not in git): runs/NAME_sS (training; NAME: sacp_guide, sac_guide, ...,
# sacp_depth, sacp_lidar), runs/export_NAME_sS (and export_sacp_compact_s0), runs/eval_NAME_sS,
# runs/eval_ros_NAME_sS.
set -eo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
DATA=docs/results/data
PAPER_SCENARIOS=(mission_1 mission_2 mission_3 generalization_1 generalization_2)
FAMILIES=(validation/forest validation/baffles validation/warehouse)
SCENARIOS=("${PAPER_SCENARIOS[@]}" "${FAMILIES[@]}" training_broad)

# method -> "run-name algo config sensors transitions"; the eval names are results.yaml's
# (METHOD_SS, upper case)
declare -A METHOD=(
  [sacp]="sacp_guide sacp trainer/configs/sacp_guide.yaml fusion 300000"
  [sacp_depth]="sacp_depth sacp trainer/configs/sacp_depth.yaml depth 300000"
  [sacp_lidar]="sacp_lidar sacp trainer/configs/sacp_guide.yaml lidar 300000"
  [sac]="sac_guide sac trainer/configs/baselines_guide.yaml fusion 300000"
  [td3]="td3_guide td3 trainer/configs/baselines_guide.yaml fusion 300000"
  [ddpg]="ddpg_guide ddpg trainer/configs/baselines_guide.yaml fusion 300000"
  [ppo]="ppo_guide ppo trainer/configs/baselines_guide.yaml fusion 300000"
  [ppo600]="ppo_guide600 ppo trainer/configs/baselines_guide.yaml fusion 600000"
  [td3pen]="td3pen td3 trainer/configs/baselines_guide_penalty.yaml fusion 300000"
  [ddpgpen]="ddpgpen ddpg trainer/configs/baselines_guide_penalty.yaml fusion 300000"
)
ORDER=(sacp sac td3 ddpg ppo ppo600 sacp_depth sacp_lidar td3pen ddpgpen)

log() { echo "[reproduce] $(date +%T) $*"; }

# train_one METHOD SEED: runs/<run-name>_sS. SAC-P's fusion run of the seed pre-trains the depth
# encoder that every other depth-reading run of that seed reuses (the same features), as
# scripts/train_baselines.sh does. Without that run (a fresh machine, ONLY without sacp) each run
# pre-trains its own from the same config and seed: the pre-training is deterministic, so the
# encoder is the same (seed 1 on 2026-12-23: SAC's and TD3's encoder.pt bit-identical).
train_one() {
  local name algo cfg sensors steps out args
  read -r name algo cfg sensors steps <<<"${METHOD[$1]}"
  out=runs/${name}_s$2
  [[ -f $out/summary.json ]] && { log "$out done"; return 0; }
  args=(--algo "$algo" --config "$cfg" --sensors "$sensors" --seed "$2" --steps "$steps" --out "$out"
    --quiet)
  [[ -f $out/checkpoint.pkl ]] && args+=(--resume)
  [[ $1 != sacp && $sensors != lidar && -f runs/sacp_guide_s$2/encoder.pt ]] &&
    args+=(--encoder "runs/sacp_guide_s$2/encoder.pt")
  log "train $out"
  nice -n 10 .venv/bin/uav-fusion-train "${args[@]}" >>"$out.log" 2>&1
}

# evaluate_one METHOD SEED: export the selected actor (--best), the in-process protocol and, for
# SAC-P, the ROS path; then copy the logs into docs/results/data.
evaluate_one() {
  local name run label ros=
  read -r name _ <<<"${METHOD[$1]}"
  run=runs/${name}_s$2
  label="$(tr '[:lower:]' '[:upper:]' <<<"$1")_S$2"
  [[ $1 == sacp ]] && ros=ros
  .venv/bin/uav-fusion-export --run "$run" --out "runs/export_${name}_s$2" --best \
    >"runs/export_${name}_s$2.log" 2>&1
  protocols "$label" "runs/export_${name}_s$2" "$run/sim.yaml" "${name}_s$2" "$ros"
  collect_training "$run"
}

# evaluate_compact SEED: SAC-P's exported model of the seed with its depth CNN distilled into the
# compact one (uav-fusion-distill; the actor kept), on the same protocols as SAC-P. Seed 0's is
# models/sacp_fusion_compact (distilled from models/sacp_fusion, which is SACP_S0).
evaluate_compact() {
  local out=runs/export_sacp_compact_s$1
  log "distil runs/export_sacp_guide_s$1 -> $out"
  .venv/bin/uav-fusion-distill --model "runs/export_sacp_guide_s$1" --out "$out" --no-progress \
    >"$out.log" 2>&1
  protocols "SACP_COMPACT_S$1" "$out" "runs/sacp_guide_s$1/sim.yaml" "sacp_compact_s$1" ros
}

# protocols LABEL MODEL_DIR SIM_CONFIG NAME [ros]: the in-process protocol of the model as LABEL
# (runs/eval_NAME) and, with "ros", the ROS path (runs/eval_ros_NAME); their logs into
# docs/results/data (LABEL, ros_LABEL).
protocols() {
  log "evaluate $1"
  .venv/bin/uav-fusion-eval --methods "$1=$2" --scenarios "${SCENARIOS[@]}" --seeds 0 1 2 \
    --episodes 100 --num-envs 16 --trajectories 1 --sim-config "$3" --out "runs/eval_$4" \
    >"runs/eval_$4.log" 2>&1
  collect_eval "runs/eval_$4" "$1"
  if [[ ${5:-} == ros ]]; then
    ros_protocol "$1=$2" "runs/eval_ros_$4"
    collect_eval "runs/eval_ros_$4" "ros_$1"
  fi
}

# ros_protocol METHOD OUT: the ROS path, safety filter on: 50 episodes per paper scenario, 30 per
# family of ours, evaluation seed 0; OUT/episodes.jsonl holds both.
ros_protocol() {
  .venv/bin/uav-fusion-eval --methods "$1" --scenarios "${PAPER_SCENARIOS[@]}" --seeds 0 \
    --episodes 50 --path ros --trajectories 0 --out "$2/paper" >"$2.paper.log" 2>&1
  .venv/bin/uav-fusion-eval --methods "$1" --scenarios "${FAMILIES[@]}" --seeds 0 \
    --episodes 30 --path ros --trajectories 0 --out "$2/ours" >"$2.ours.log" 2>&1
  cat "$2/paper/episodes.jsonl" "$2/ours/episodes.jsonl" >"$2/episodes.jsonl"
}

# collect_eval EVAL_DIR NAME: its episodes (and in-process timings) as docs/results/data/eval/NAME.*
collect_eval() {
  mkdir -p "$DATA/eval"
  gzip -9 -n -c "$1/episodes.jsonl" >"$DATA/eval/$2.jsonl.gz"
  if [[ -f $1/timings.json ]]; then gzip -9 -n -c "$1/timings.json" >"$DATA/eval/$2.timings.json.gz"; fi
  log "collected $1 -> $DATA/eval/$2.jsonl.gz"
}

# collect_training RUN: the run's small logs (no checkpoint, buffer or weights) as
# docs/results/data/training/<run's name>/
collect_training() {
  local dst=$DATA/training/$(basename "$1") f
  mkdir -p "$dst"
  for f in config.json progress.csv eval.jsonl summary.json sim.yaml; do
    if [[ -f $1/$f ]]; then cp "$1/$f" "$dst/$f"; fi
  done
  log "collected $1 -> $dst"
}

main() {
  if [[ ${1:-} == --retrain ]]; then
    shift
    seeds=("$@")
    [[ ${#seeds[@]} -gt 0 ]] || seeds=(0 1 2)
    read -r -a only <<<"${ONLY:-${ORDER[*]} sacp_compact classical}"
    bash catkin_ws_setup.sh
    source .catkin_ws/devel/setup.bash
    mkdir -p runs  # not in git: a fresh clone has none
    for s in "${seeds[@]}"; do
      for m in "${ORDER[@]}"; do
        [[ " ${only[*]} " == *" $m "* ]] || continue
        train_one "$m" "$s"
        evaluate_one "$m" "$s"
        if [[ $m == sacp && $s == 0 && " ${only[*]} " == *" sacp_compact "* ]]; then
          evaluate_compact "$s"
        fi
      done
    done
    if [[ " ${only[*]} " == *" classical "* ]]; then
      log "evaluate the classical planners and the oracle"
      # config/sim.yaml: the planners steer on the straight-line goal (no guide), as the paper's
      .venv/bin/uav-fusion-eval --methods apf dwa oracle --scenarios "${SCENARIOS[@]}" --seeds 0 1 2 \
        --episodes 100 --num-envs 16 --out runs/eval_classical >runs/eval_classical.log 2>&1
      collect_eval runs/eval_classical classical
      for p in apf dwa; do
        ros_protocol "$p" "runs/eval_ros_$p"
        collect_eval "runs/eval_ros_$p" "ros_${p^^}"
      done
    fi
  fi

  [[ -x .venv/bin/uav-fusion-results ]] || bash catkin_ws_setup.sh
  .venv/bin/uav-fusion-results "$DATA/results.yaml" --out docs/results.md --readme README.md
}

# sourced (for its functions, e.g. by a queue of one's own), it only defines them
if [[ ${BASH_SOURCE[0]} == "$0" ]]; then main "$@"; fi
