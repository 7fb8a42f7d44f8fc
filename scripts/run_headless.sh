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

if [ ! -f "$REPO/launch/sim_navigation.launch" ]; then
  echo
  echo "==> [run] the full stack is not built yet. What exists:"
  rospack plugins --attrib=plugin nodelet | grep -q uav_fusion_nav && \
    echo "    - nodelets: $(grep -o 'name="uav_fusion_nav/[a-z_0-9]*"' "$REPO/nodelet_plugins.xml" | cut -d'"' -f2 | tr '\n' ' ')"
  echo "    - the headless ODE simulator: roslaunch uav_fusion_nav sim.launch scenario:=mission_1"
  echo "    Missing: the trained policy and its nodelets (issues 4, 7), hence launch/sim_navigation.launch."
  exit 0
fi
mkdir -p "$REPO/runs"
exec roslaunch uav_fusion_nav sim_navigation.launch log_dir:="$REPO/runs/headless" "$@"
