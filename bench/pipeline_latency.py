#!/usr/bin/python3
"""Benchmark (not a test): end-to-end decision latency of the full ROS pipeline in lockstep.

Runs sim_navigation.launch for N episodes; the sim nodelet measures, for every decision, the wall
time from publishing a state (cloud, depth image, odom, ...) to receiving the stack's cmd_vel,
i.e. lidar_downsample + depth_encoder + policy + safety_filter + transport, and logs p50/p99 per
episode in episodes.jsonl. This script aggregates them (weighted by decisions).

Run (workspace sourced):
    bench/pipeline_latency.py --model models/sacp_fusion --episodes 10 [--no-safety]
        [--launch-arg safety_planar:=false ...]
"""

import argparse
import json
import subprocess
import tempfile
from pathlib import Path


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--model", required=True, help="exported model directory")
    p.add_argument("--episodes", type=int, default=10)
    p.add_argument("--scenario", default="mission_1")
    p.add_argument("--no-safety", action="store_true", help="safety filter as pass-through")
    p.add_argument(
        "--launch-arg",
        action="append",
        default=[],
        metavar="NAME:=VALUE",
        help="passed to sim_navigation.launch (e.g. safety_resolution_m:=0.05)",
    )
    args = p.parse_args()
    log_dir = Path(tempfile.mkdtemp(prefix="ufn_latency_"))
    cmd = [
        "roslaunch",
        "uav_fusion_nav",
        "sim_navigation.launch",
        f"model_dir:={Path(args.model).resolve()}",
        f"episodes:={args.episodes}",
        f"scenario:={args.scenario}",
        f"log_dir:={log_dir}",
        f"safety:={'false' if args.no_safety else 'true'}",
        *args.launch_arg,
    ]
    subprocess.run(
        cmd,
        check=False,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        timeout=900,
    )
    rows = [
        json.loads(x) for x in (log_dir / "episodes.jsonl").read_text().splitlines() if x.strip()
    ]
    lat = [r["response_ms"] for r in rows if "response_ms" in r]
    n = sum(x["n"] for x in lat)
    p50 = sum(x["p50"] * x["n"] for x in lat) / n
    p99 = max(x["p99"] for x in lat)
    print(
        f"full pipeline, {len(rows)} episodes, {n} decisions, safety filter "
        f"{'off' if args.no_safety else 'on'}: state published -> cmd_vel received: "
        f"p50 {p50:.2f} ms (decision-weighted mean of episode medians), "
        f"p99 {p99:.2f} ms (worst episode p99), max {max(x['max'] for x in lat):.2f} ms"
    )
    print(
        "reproduce: bench/pipeline_latency.py "
        + " ".join(
            [
                f"--model {args.model}",
                f"--episodes {args.episodes}",
                f"--scenario {args.scenario}",
            ]
            + (["--no-safety"] if args.no_safety else [])
            + [f"--launch-arg {a}" for a in args.launch_arg]
        )
    )


if __name__ == "__main__":
    main()
