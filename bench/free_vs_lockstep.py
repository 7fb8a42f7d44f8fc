#!/usr/bin/python3
"""Benchmark (not a test): success of the full ROS stack in lockstep and in free mode.

Runs sim_navigation.launch once per mode for N + 1 episodes (same scenario, seed and model, safety
filter on) and prints the outcomes of episodes 1..N of each: in free mode the sim runs while the
stack loads, so episode 0 is flown only in part and is left out of both. Free mode uses the
default sensor rates (LiDAR 10, camera 30, odometry 50 Hz of sim time) unless given.

Run (workspace sourced):
    bench/free_vs_lockstep.py --episodes 30 [--scenario mission_1] [--real-time-factor 4]
        [--model models/sacp_fusion_compact] [--launch-arg camera_rate_hz:=15 ...]
"""

import argparse
import collections
import json
import subprocess
import tempfile
from pathlib import Path


def run(mode, args):
    log_dir = Path(tempfile.mkdtemp(prefix=f"ufn_{mode}_"))
    cmd = [
        "roslaunch",
        "uav_fusion_nav",
        "sim_navigation.launch",
        f"model_dir:={Path(args.model).resolve()}",
        f"scenario:={args.scenario}",
        f"seed:={args.seed}",
        f"episodes:={args.episodes + 1}",
        f"mode:={mode}",
        f"real_time_factor:={args.real_time_factor}",
        f"log_dir:={log_dir}",
    ] + (args.launch_arg if mode == "free" else [])
    subprocess.run(cmd, check=False, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    lines = (log_dir / "episodes.jsonl").read_text().splitlines()
    return [json.loads(line) for line in lines][1:]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--episodes", type=int, default=30)
    p.add_argument("--scenario", default="mission_1")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--real-time-factor", type=float, default=4.0, help="free mode")
    repo = Path(__file__).resolve().parents[1]
    p.add_argument("--model", default=str(repo / "models/sacp_fusion_compact"))
    p.add_argument(
        "--launch-arg",
        action="append",
        default=[],
        metavar="NAME:=VALUE",
        help="passed to sim_navigation.launch in free mode",
    )
    args = p.parse_args()
    for mode in ("lockstep", "free"):
        eps = run(mode, args)
        n = len(eps)
        outcomes = collections.Counter(e["outcome"] for e in eps)
        ok = [e for e in eps if e["outcome"] == "success"]
        steps = sum(e["steps"] for e in ok) / max(1, len(ok))
        wall = sum(e["wall_time_s"] for e in eps) / max(1, n)
        print(
            f"{mode:8s} {args.scenario} seed {args.seed}: {outcomes['success']}/{n} success "
            f"({100.0 * outcomes['success'] / max(1, n):.1f} %), {dict(outcomes)}, "
            f"mean decisions of successes {steps:.1f}, wall {wall:.1f} s/episode",
            flush=True,
        )


if __name__ == "__main__":
    main()
