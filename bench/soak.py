#!/usr/bin/env python3
"""Benchmark (not a test): soak of the ROS stack in lockstep, with the processes' memory sampled.

Runs sim_navigation.launch (the sim nodelet standalone, the navigation stack in its nodelet
manager, the safety filter on) for N episodes on a private ROS master, and samples the resident
memory (RSS) of the nodelet manager and of the sim every few seconds. Writes, into --out:
memory.csv (wall time, episodes logged, RSS per process), episodes.jsonl (the sim's episode log),
summary.json (outcome counts, the launch's exit code, RSS after the warm-up and at the end, the
growth in per cent) and soak.png (RSS against episodes). Growth is measured from the warm-up
(--warmup episodes, default 10 % of the run: maps, allocator pools and caches fill) to the end,
each the median of the samples in a window of 3 % of the run's episodes around it.

Run (workspace sourced; 10,000 episodes take a few hours on the idle 2-core machine):
    .venv/bin/python bench/soak.py --episodes 10000 --out /tmp/soak
        [--model models/sacp_fusion_compact] [--scenario training_broad] [--seed 0]
        [--sample-s 5] [--no-safety] [--config YAML] [--perfect-sensing]
"""

import argparse
import csv
import json
import subprocess
import sys
import time
from pathlib import Path
from urllib.parse import urlparse

import psutil
import yaml
from tqdm import tqdm

from uav_fusion_nav_trainer.harness import private_master, sim_navigation_command
from uav_fusion_nav_trainer.paths import default_sim_config

ROLES = ("manager", "sim")  # the navigation stack's nodelet manager, the standalone sim nodelet


def ros_processes(port: int) -> dict[str, psutil.Process]:
    """The nodelet processes of the ROS master on `port`, by role."""
    found = {}
    for p in psutil.process_iter(["cmdline"]):
        cmd = p.info["cmdline"] or []
        if len(cmd) < 3 or not cmd[0].endswith("nodelet"):
            continue
        role = {"manager": "manager", "standalone": "sim"}.get(cmd[1])
        if role is None:
            continue
        try:
            # roslaunch -p sets the URI with the host name: compare the port
            if urlparse(p.environ().get("ROS_MASTER_URI", "")).port == port:
                found[role] = p
        except (psutil.AccessDenied, psutil.NoSuchProcess):
            continue
    return found


def count_lines(path: Path) -> int:
    """Complete lines in `path` (0 if absent)."""
    try:
        with path.open("rb") as f:
            return sum(1 for line in f if line.endswith(b"\n"))
    except FileNotFoundError:
        return 0


def median(xs: list[float]) -> float:
    s = sorted(xs)
    n = len(s)
    return s[n // 2] if n % 2 else 0.5 * (s[n // 2 - 1] + s[n // 2])


def rss_at(rows: list[dict], role: str, episode: float, window: float) -> float | None:
    """Median RSS (MiB) of `role` over the samples within `window` episodes of `episode`."""
    xs = [
        r[role] for r in rows if r.get(role) is not None and abs(r["episodes"] - episode) <= window
    ]
    return median(xs) if xs else None


def plot(rows: list[dict], warmup: int, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 3.5))
    for role in ROLES:
        pts = [(r["episodes"], r[role]) for r in rows if r.get(role) is not None]
        if pts:
            ax.plot(*zip(*pts, strict=True), label=role)
    ax.axvline(warmup, color="gray", ls="--", lw=1, label="end of warm-up")
    ax.set_xlabel("episodes")
    ax.set_ylabel("RSS (MiB)")
    ax.set_ylim(bottom=0)
    ax.legend()
    ax.set_title("ROS stack soak: resident memory")
    fig.tight_layout()
    fig.savefig(out, dpi=100)


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--episodes", type=int, default=10000)
    p.add_argument(
        "--model",
        default="models/sacp_fusion_compact",
        help="exported model directory (default: the launch files' default)",
    )
    p.add_argument("--scenario", default="training_broad", help="scenario name or YAML path")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--sample-s", type=float, default=5.0, help="s of wall time between samples")
    p.add_argument("--warmup", type=int, default=None, help="episodes (default: 10 %% of the run)")
    p.add_argument("--no-safety", action="store_true", help="safety filter as pass-through")
    p.add_argument(
        "--config", type=Path, help="sim config of the sim and the stack (default config/sim.yaml)"
    )
    p.add_argument(
        "--perfect-sensing",
        action="store_true",
        help="the config with LiDAR and depth noise 0 (OUT/sim_perfect_sensing.yaml): the safety "
        "filter's guarantee holds for exact ranges, the sim's collision test reads the noisy ones",
    )
    p.add_argument("--out", type=Path, required=True, help="output directory")
    args = p.parse_args()
    if args.episodes < 10 or args.sample_s <= 0:
        p.error("--episodes must be >= 10 and --sample-s > 0")
    warmup = args.warmup if args.warmup is not None else args.episodes // 10
    if not 0 <= warmup < args.episodes:
        p.error("--warmup must be in [0, episodes)")
    args.out.mkdir(parents=True, exist_ok=True)
    if args.perfect_sensing:
        cfg = yaml.safe_load((args.config or default_sim_config()).read_text())
        cfg["lidar"]["noise_std_m"] = 0.0
        cfg["camera"]["noise_std_at_1m_m"] = 0.0
        args.config = args.out / "sim_perfect_sensing.yaml"
        args.config.write_text(yaml.safe_dump(cfg, sort_keys=False))
    log = args.out / "episodes.jsonl"
    log.unlink(missing_ok=True)

    rows: list[dict] = []
    t0 = time.monotonic()
    with private_master() as (port, env), (args.out / "roslaunch.log").open("w") as launch_log:
        cmd = sim_navigation_command(
            port,
            args.scenario,
            args.seed,
            args.episodes,
            args.out.resolve(),
            safety=not args.no_safety,
            model_dir=Path(args.model),
            config=args.config,
        )
        proc = subprocess.Popen(cmd, env=env, stdout=launch_log, stderr=subprocess.STDOUT)
        bar = tqdm(total=args.episodes, unit="ep", desc="soak")
        procs: dict[str, psutil.Process] = {}
        try:
            while proc.poll() is None:
                if len(procs) < len(ROLES):
                    procs.update(ros_processes(port))
                row = {"t_s": round(time.monotonic() - t0, 1), "episodes": count_lines(log)}
                for role in ROLES:
                    try:
                        row[role] = (
                            round(procs[role].memory_info().rss / 2**20, 2)
                            if role in procs
                            else None
                        )
                    except psutil.NoSuchProcess:
                        row[role] = None
                rows.append(row)
                bar.update(row["episodes"] - bar.n)
                bar.set_postfix({r: f"{row[r]:.0f}MiB" for r in ROLES if row[r] is not None})
                time.sleep(args.sample_s)
        finally:
            if proc.poll() is None:
                proc.terminate()
                proc.wait(timeout=30)
            bar.close()

    with (args.out / "memory.csv").open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=["t_s", "episodes", *[f"{r}" for r in ROLES]])
        w.writeheader()
        w.writerows(rows)
    episodes = (
        [json.loads(x) for x in log.read_text().splitlines() if x.strip()] if log.exists() else []
    )
    outcomes: dict[str, int] = {}
    for e in episodes:
        outcomes[e["outcome"]] = outcomes.get(e["outcome"], 0) + 1
    window = max(1.0, 0.03 * args.episodes)
    memory = {}
    for role in ROLES:
        start = rss_at(rows, role, warmup, window)
        end = rss_at(rows, role, len(episodes), window)
        memory[role] = {
            "rss_after_warmup_mib": start,
            "rss_end_mib": end,
            "rss_max_mib": max((r[role] for r in rows if r.get(role) is not None), default=None),
            "growth_pct": None if not (start and end) else round(100.0 * (end - start) / start, 2),
        }
    summary = {
        "command": " ".join(sys.argv),
        "episodes_requested": args.episodes,
        "episodes_logged": len(episodes),
        "roslaunch_exit_code": proc.returncode,
        "wall_s": round(time.monotonic() - t0, 1),
        "warmup_episodes": warmup,
        "outcomes": outcomes,
        "memory": memory,
    }
    (args.out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    plot(rows, warmup, args.out / "soak.png")
    print(json.dumps(summary, indent=2))
    ok = proc.returncode == 0 and len(episodes) == args.episodes
    if not ok:
        print(
            f"soak: FAILED (exit {proc.returncode}, {len(episodes)} of {args.episodes} episodes;"
            f" see {args.out / 'roslaunch.log'})",
            file=sys.stderr,
        )
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
