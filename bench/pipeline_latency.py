#!/usr/bin/python3
"""Benchmark (not a test): end-to-end decision latency of the full ROS pipeline in lockstep.

Runs sim_navigation.launch for N episodes on a private ROS master; the sim nodelet measures, for
every decision, the wall time from publishing a state (cloud, depth image, odom, ...) to receiving
the stack's cmd_vel, i.e. lidar_downsample + depth_encoder + policy + safety_filter + transport,
and logs p50/p99 per episode in episodes.jsonl. This script aggregates them (weighted by
decisions). With --stages it also listens to /diagnostics and prints, per nodelet and input, the
wall time its callbacks took (validation and the work; mean and max since start, the nodelets'
own counters), and the policy's decision and the filter's check time: where the time goes.
With --trace the nodelets log each callback's entry and exit (UFN_TRACE_DIR, ros/trace.h) and
bench/pipeline_trace.py prints a typical decision's timeline: when each callback starts after the
state is out and how long it takes, which separates waiting (transport, a busy worker) from work.

Run (workspace sourced):
    .venv/bin/python bench/pipeline_latency.py --model models/sacp_fusion --episodes 10
        [--no-safety] [--stages] [--trace] [--launch-arg sim_in_stack:=true ...]
"""

import argparse
import json
import os
import subprocess
import tempfile
import threading
from pathlib import Path

from uav_fusion_nav_trainer.harness import private_master, sim_navigation_command


class DiagnosticsListener:
    """The newest /diagnostics status of each nodelet of namespace `ns`."""

    def __init__(self, ns: str = "uav") -> None:
        import rospy
        from diagnostic_msgs.msg import DiagnosticArray

        self.prefix = ns + "/"
        self.latest: dict[str, dict[str, str]] = {}
        self.lock = threading.Lock()
        rospy.init_node("ufn_latency_bench", anonymous=True, disable_signals=True)
        rospy.Subscriber("/diagnostics", DiagnosticArray, self.on_msg, queue_size=100)

    def on_msg(self, msg) -> None:
        with self.lock:
            for s in msg.status:
                head = s.name.split(":", 1)[0]
                if head.startswith(self.prefix) and s.values:
                    self.latest[head[len(self.prefix) :]] = {kv.key: kv.value for kv in s.values}

    def report(self) -> list[str]:
        lines = []
        with self.lock:
            latest = dict(self.latest)
        for nodelet in sorted(latest):
            v = latest[nodelet]
            for key, value in sorted(v.items()):
                if key.endswith(": handling time mean since start (ms)"):
                    topic = key.split(": ", 1)[0]
                    longest = v.get(f"{topic}: handling time max since start (ms)", "n/a")
                    n = v.get(f"{topic}: received", "?")
                    lines.append(
                        f"  {nodelet:<17} {topic:<32} {n:>6} msgs  mean {value} ms  "
                        f"max {longest} ms"
                    )
            for key in ("LiDAR branch ahead of the depth features", "goal guide"):
                if key in v:  # how often the decision's work on the scan was done ahead
                    lines.append(f"  {nodelet:<17} {key}: {v[key]}")
            for what in ("decision", "check"):
                if f"{what} time mean (ms)" in v:
                    lines.append(
                        f"  {nodelet:<17} {what + ' (last window)':<32}         mean "
                        f"{v[what + ' time mean (ms)']} ms  p99 {v[what + ' time p99 (ms)']} ms"
                    )
        return lines


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--model", required=True, help="exported model directory")
    p.add_argument("--episodes", type=int, default=10)
    p.add_argument("--scenario", default="mission_1")
    p.add_argument("--no-safety", action="store_true", help="safety filter as pass-through")
    p.add_argument("--stages", action="store_true", help="per-nodelet callback times too")
    p.add_argument(
        "--trace",
        action="store_true",
        help="trace every callback (UFN_TRACE_DIR) and print a decision's timeline "
        "(bench/pipeline_trace.py)",
    )
    p.add_argument(
        "--launch-arg",
        action="append",
        default=[],
        metavar="NAME:=VALUE",
        help="passed to sim_navigation.launch (e.g. safety_resolution_m:=0.05)",
    )
    args = p.parse_args()
    log_dir = Path(tempfile.mkdtemp(prefix="ufn_latency_"))
    with private_master() as (port, env):
        listener = None
        if args.stages:
            os.environ["ROS_MASTER_URI"] = env["ROS_MASTER_URI"]
            listener = DiagnosticsListener()
        if args.trace:
            env = dict(env, UFN_TRACE_DIR=str(log_dir))
        cmd = sim_navigation_command(
            port,
            args.scenario,
            0,
            args.episodes,
            log_dir,
            not args.no_safety,
            model_dir=Path(args.model),
        )
        subprocess.run(
            cmd + args.launch_arg,
            check=False,
            env=env,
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
    if listener is not None:
        print("per nodelet and input: wall time in the callback (validation and the work):")
        print("\n".join(listener.report()))
    if args.trace:
        from pipeline_trace import report

        print(f"where a decision's time goes (trace in {log_dir}):")
        print("\n".join(report(log_dir)))
    print(
        "reproduce: .venv/bin/python bench/pipeline_latency.py "
        + " ".join(
            [
                f"--model {args.model}",
                f"--episodes {args.episodes}",
                f"--scenario {args.scenario}",
            ]
            + (["--no-safety"] if args.no_safety else [])
            + (["--stages"] if args.stages else [])
            + (["--trace"] if args.trace else [])
            + [f"--launch-arg {a}" for a in args.launch_arg]
        )
    )


if __name__ == "__main__":
    main()
