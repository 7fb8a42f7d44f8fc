#!/usr/bin/env bash
# The navigator's tables (docs/training.md): per scenario family the oracle's feasibility ceiling,
# the policy raw (in-process), DWA and APF over 3 seeds, and the policy through the ROS stack with
# the safety filter on (lockstep), merged into one report (OUT/tables.md, figures).
#
# Usage: bash scripts/eval_navigator.sh [MODEL_DIR] [OUT] [EPISODES] [ROS_EPISODES] [ROS_SEEDS]
#   defaults: models/sacp_fusion results/navigator 100 50 "0"
set -eo pipefail
REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$REPO"
# shellcheck disable=SC1091
source .catkin_ws/devel/setup.bash
MODEL="${1:-models/sacp_fusion}"
OUT="${2:-results/navigator}"
EPISODES="${3:-100}"
ROS_EPISODES="${4:-50}"
read -r -a ROS_SEEDS <<< "${5:-0}"
PAPER="mission_1 mission_2 mission_3 generalization_1 generalization_2"
OURS="validation/forest validation/baffles validation/warehouse training_broad"
EVAL=.venv/bin/uav-fusion-eval
# shellcheck disable=SC2086
$EVAL --methods oracle "$MODEL" dwa apf --scenarios $PAPER $OURS --seeds 0 1 2 \
  --episodes "$EPISODES" --out "$OUT/in_process"
# shellcheck disable=SC2086
$EVAL --methods "$MODEL" --scenarios $PAPER $OURS --seeds "${ROS_SEEDS[@]}" \
  --episodes "$ROS_EPISODES" --path ros --trajectories 0 --out "$OUT/ros"
$EVAL --report-only --merge "$OUT/in_process" "$OUT/ros" --out "$OUT"
