#!/usr/bin/env bash
# Benchmark (not a test): the full pipeline's latency (bench/pipeline_latency.py) of two builds,
# run alternately (A, B, A, B, ...) so that a drifting host affects both alike, with the median
# of each build's p50 and p99 and the pairs' p50 differences at the end.
#
#   bash bench/latency_ab.sh A_TREE A_WORKSPACE B_TREE B_WORKSPACE [PAIRS] [-- ARGS...]
#
# A_TREE / B_TREE: source trees (bench/pipeline_latency.py and models/ are taken from each);
# A_WORKSPACE / B_WORKSPACE: their catkin workspaces (devel/setup.bash is sourced for each run);
# PAIRS: default 5; ARGS go to pipeline_latency.py (default: --model models/sacp_fusion_compact
# --episodes 20). PAUSE_TRAININGS=1 stops every running uav-fusion-train (SIGSTOP) for the
# duration and resumes it after (SIGCONT), for idle figures beside a training. Example (main's
# workspace against a branch built in a second worktree and workspace):
#   PAUSE_TRAININGS=1 bash bench/latency_ab.sh . .catkin_ws ../wt ../ws 6
set -eo pipefail
[[ $# -ge 4 ]] || { sed -n 2,16p "$0"; exit 2; }
trees=("$(realpath "$1")" "$(realpath "$3")")
spaces=("$(realpath "$2")" "$(realpath "$4")")
shift 4
pairs=5
if [[ $# -gt 0 && $1 != -- ]]; then pairs=$1; shift; fi
[[ ${1:-} == -- ]] && shift
args=("$@")
[[ ${#args[@]} -gt 0 ]] || args=(--model models/sacp_fusion_compact --episodes 20)
python="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/.venv/bin/python"  # not realpath: a venv
for i in 0 1; do
  [[ -f ${spaces[$i]}/devel/setup.bash ]] || { echo "no ${spaces[$i]}/devel/setup.bash" >&2; exit 2; }
done

if [[ ${PAUSE_TRAININGS:-0} == 1 ]]; then
  paused=$(pgrep -f uav-fusion-train | tr '\n' ' ' || true)
  if [[ -n $paused ]]; then
    trap 'kill -CONT $paused 2>/dev/null || true' EXIT
    kill -STOP $paused
    echo "[latency_ab] paused trainings: $paused"
  fi
fi

out=$(mktemp)
for ((p = 1; p <= pairs; ++p)); do
  for i in 0 1; do
    label=$([[ $i == 0 ]] && echo A || echo B)
    log=$(cd "${trees[$i]}" && source "${spaces[$i]}/devel/setup.bash" &&
      "$python" bench/pipeline_latency.py "${args[@]}" 2>&1 || true)
    line=$(grep "full pipeline" <<<"$log" || true)
    [[ -n $line ]] || { echo "[latency_ab] $label$p failed:" >&2; tail -5 <<<"$log" >&2; }
    p50=$(grep -oP 'p50 \K[0-9.]+' <<<"$line" || echo nan)
    p99=$(grep -oP 'p99 \K[0-9.]+' <<<"$line" || echo nan)
    max=$(grep -oP 'max \K[0-9.]+' <<<"$line" || echo nan)
    echo "$label $p $p50 $p99 $max" >>"$out"
    printf '[latency_ab] %s%d  p50 %s ms  p99 %s ms  max %s ms\n' "$label" "$p" "$p50" "$p99" "$max"
  done
done
"$python" - "$out" <<'EOF'
import statistics, sys
rows = [line.split() for line in open(sys.argv[1])]
runs = {lab: [(float(a), float(b)) for l, _, a, b, _ in rows if l == lab] for lab in "AB"}
for lab, v in runs.items():
    print(f"[latency_ab] {lab}: median p50 {statistics.median(x for x, _ in v):.2f} ms, "
          f"median p99 {statistics.median(y for _, y in v):.2f} ms over {len(v)} runs")
d = [b[0] - a[0] for a, b in zip(runs["A"], runs["B"])]
lower = sum(x < 0 for x in d)
print(f"[latency_ab] B - A p50 per pair: {' '.join(f'{x:+.2f}' for x in d)} ms "
      f"(median {statistics.median(d):+.2f}; B lower in {lower} of {len(d)})")
EOF
rm -f "$out"
