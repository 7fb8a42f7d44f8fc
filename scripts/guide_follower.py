#!/usr/bin/env python3
"""Diagnostic: how far the goal guide's bearing alone leads (no learned policy). Flies each
episode with a pure-pursuit law on the state's bearing (w = 2.5 theta clamped to the limits,
v = v_max (1 - |theta| / 1.2) floored at 0), the guide on (observation.guide.enabled), and prints
the outcomes. The follower knows nothing of the scan beyond what the guide maps, so its
collisions are corners it cuts: the ceiling of the guide as a planner, not of a policy on it.

  python3 scripts/guide_follower.py scenarios/validation/baffles.yaml --episodes 100
"""

import argparse
import collections
import math
import sys
from pathlib import Path

import uav_fusion_nav_sim as sim
import yaml


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scenario")
    ap.add_argument("--episodes", type=int, default=100)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument(
        "--sim-config", default=str(Path(__file__).resolve().parents[1] / "config/sim.yaml")
    )
    args = ap.parse_args()
    cfg = yaml.safe_load(Path(args.sim_config).read_text())
    cfg.setdefault("observation", {}).setdefault("guide", {})["enabled"] = True
    config = sim.parse_sim_config(yaml.safe_dump(cfg))
    s = sim.Simulator(config, sim.load_scenario(args.scenario))
    outcomes = collections.Counter()
    for episode in range(args.episodes):
        s.reset(args.seed, episode)
        while s.outcome == 0:
            state = s.observation()["state"]
            theta = math.atan2(2.0 * state[1] - 1.0, 2.0 * state[2] - 1.0)
            w = max(-1.0, min(1.0, 2.5 * theta)) * config.w_max_radps
            v = max(0.0, 1.0 - abs(theta) / 1.2) * config.v_max_mps
            s.step(v, w)
        outcomes[sim.OUTCOMES[s.outcome]] += 1
    n = sum(outcomes.values())
    print(
        f"{args.scenario} seed {args.seed}, {n} episodes: "
        + ", ".join(f"{k} {100.0 * v / n:.1f} %" for k, v in outcomes.most_common())
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
