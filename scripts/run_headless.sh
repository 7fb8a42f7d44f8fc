#!/usr/bin/env bash
# The main job: the headless simulator with the navigation stack and the shipped policy, logging
# episodes to runs/ (no rviz). Sets the machine up first when needed.
#
# Usage: bash scripts/run_headless.sh [roslaunch args, e.g. scenario:=mission_1 episodes:=10]
set -eo pipefail
REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
WS="${UFN_WS:-$REPO/.catkin_ws}"
export UFN_WS="$WS"
bash "$REPO/catkin_ws_setup.sh"
# shellcheck disable=SC1091
source "$WS/devel/setup.bash"

model="$REPO/models/sacp_fusion_compact"  # launch files' default: the actor of models/sacp_fusion, its CNN distilled
if [ ! -f "$model/manifest.json" ]; then
  echo "!!! [run] no shipped policy at $model (train and export one: docs/training.md)" >&2
  exit 1
fi
echo "==> [run] headless sim + navigation stack, policy $(grep -o '"model_id": "[^"]*"' "$model/manifest.json" | cut -d'"' -f4)"
log_dir="$REPO/runs/headless"
mkdir -p "$log_dir"
rm -f "$log_dir/episodes.jsonl"  # this run's log only
roslaunch uav_fusion_nav sim_navigation.launch log_dir:="$log_dir" "$@"
echo
echo "==> [run] episodes logged to $log_dir/episodes.jsonl:"
/usr/bin/python3 "$REPO/scripts/summarize_episodes.py" "$log_dir/episodes.jsonl"
