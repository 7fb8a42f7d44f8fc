#!/usr/bin/env bash
# The paper's comparative and generalization protocol (docs/evaluation.md) for one method:
# missions 1-3 and generalization 1-2, 3 seeds x 100 episodes, in-process, into results dir $2.
# Usage: bash scripts/run_protocol.sh METHOD OUT   (METHOD: apf, dwa or an exported model dir)
set -eo pipefail
cd "$(dirname "$0")/.."
source .catkin_ws/devel/setup.bash
.venv/bin/uav-fusion-eval --methods "$1" --out "$2" --seeds 0 1 2 --episodes 100 \
  --scenarios mission_1 mission_2 mission_3 generalization_1 generalization_2
