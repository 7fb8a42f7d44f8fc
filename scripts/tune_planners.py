#!/usr/bin/env python3
"""Tunes the classical baselines (APF, DWA) on the training distribution only.

    .venv/bin/python scripts/tune_planners.py --planner dwa --trials 40 --episodes 200

Random search around config/planners.yaml: each trial samples the planner's tunable parameters
from the ranges below, flies ``--episodes`` episodes of the *training* scenario (seed
``--seed``, never a mission or generalization scenario) through the C++ planner in-process, and
scores success rate (ties: fewer collisions). Prints a table, writes every trial to
``--out`` (JSONL) and the best parameters as a ``planners.yaml`` section to stdout; copying them
into config/planners.yaml is a deliberate step (docs/baselines.md records the result).
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

import numpy as np
import uav_fusion_nav_sim as sim
import yaml
from tqdm import tqdm

from uav_fusion_nav_trainer.evaluate import run_episodes
from uav_fusion_nav_trainer.paths import default_sim_config

REPO = Path(__file__).resolve().parents[1]

#: tunable parameter -> (low, high, log-uniform?)
SPACE = {
    "apf": {
        "k_rep": (0.05, 2.0, True),
        "k_tan": (0.0, 3.0, False),
        "influence_m": (0.8, 3.5, False),
        "k_w": (0.8, 4.0, False),
        "slow_distance_m": (0.3, 2.0, False),
        "safety_distance_m": (1.0, 1.4, False),
        "tie_angle_rad": (0.0, 0.6, False),
    },
    "dwa": {
        "horizon_s": (0.8, 3.0, False),
        "heading_weight": (0.3, 2.0, False),
        "clearance_weight": (0.2, 2.5, False),
        "velocity_weight": (0.05, 1.0, False),
        "safety_distance_m": (1.0, 1.4, False),
        "clearance_cap_m": (1.5, 5.0, False),
    },
}


def evaluate(planner: str, params: dict, episodes: int, seed: int, cfg) -> dict[str, float]:
    """Success, collision, ... rates of one parameter set on the training scenario."""
    with tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False) as f:
        yaml.safe_dump({planner: params}, f)
    p = sim.Decider(planner, cfg, planners=f.name)
    Path(f.name).unlink()
    return run_episodes(
        lambda o: p.act(o["lidar"], o["state"]), "training", seed, episodes, 8, "lidar"
    )


def main(argv: list[str] | None = None) -> int:
    """Entry point."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--planner", choices=sorted(SPACE), required=True)
    ap.add_argument("--trials", type=int, default=40)
    ap.add_argument("--episodes", type=int, default=200)
    ap.add_argument("--seed", type=int, default=4242, help="training-scenario episode seed")
    ap.add_argument("--search-seed", type=int, default=0)
    ap.add_argument("--config", type=Path, default=REPO / "config" / "planners.yaml")
    ap.add_argument("--out", type=Path, default=None, help="JSONL of every trial")
    args = ap.parse_args(argv)
    cfg = sim.load_sim_config(str(default_sim_config()))
    base = yaml.safe_load(args.config.read_text())[args.planner]
    rng = np.random.default_rng(args.search_seed)
    trials = [dict(base)]
    for _ in range(args.trials - 1):
        t = dict(base)
        for k, (lo, hi, log) in SPACE[args.planner].items():
            x = np.exp(rng.uniform(np.log(lo), np.log(hi))) if log else rng.uniform(lo, hi)
            t[k] = round(float(x), 3)
        trials.append(t)
    results = []
    out = args.out.open("w") if args.out else None
    for t in tqdm(trials, desc=f"tune {args.planner}", unit="trial"):
        r = evaluate(args.planner, t, args.episodes, args.seed, cfg)
        results.append((r["SR"], -r["CR"], t, r))
        if out:
            out.write(json.dumps({"params": t, "metrics": r}) + "\n")
            out.flush()
    results.sort(key=lambda x: (x[0], x[1]), reverse=True)
    print(f"{'SR':>6} {'CR':>6} {'TR':>6}  params")
    for sr, _, t, r in results[:10]:
        tuned = {k: t[k] for k in SPACE[args.planner]}
        print(f"{sr:6.3f} {r['CR']:6.3f} {r['TR']:6.3f}  {tuned}")
    print(f"# best of {len(trials)} trials x {args.episodes} training episodes (seed {args.seed}):")
    print(yaml.safe_dump({args.planner: results[0][2]}, sort_keys=False))
    return 0


if __name__ == "__main__":
    sys.exit(main())
