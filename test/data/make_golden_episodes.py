#!/usr/bin/python3
"""Writes golden_episodes.json: per episode, a SHA-256 of every observation, reward and outcome
the C++ simulator produced under a fixed goal-seeking controller, so that a change to the
simulator that should leave episodes alone (a disturbance left off, a scenario without moving
obstacles) is checked to the last bit (trainer/tests/test_golden_episodes.py).

Usage: make_golden_episodes.py OUT.json   (with the catkin workspace sourced)

Regenerate only when the simulator is meant to change what it produces, and say why in the commit.
"""

import hashlib
import json
import math
import sys
from pathlib import Path

import numpy as np
import uav_fusion_nav_sim as sim
import yaml

REPO = Path(__file__).resolve().parents[2]
# (name, overlay on config/sim.yaml): the default, then the observation's and the reward's options
# and every sensor noise stream, so each random stream's draws are covered.
CONFIGS = [
    ("default", {}),
    (
        "guide_history_noisy",
        {
            "lidar": {"noise_std_m": 0.05, "dropout_prob": 0.1},
            "camera": {"noise_std_at_1m_m": 0.01},
            "observation": {"lidar_frames": 3, "track_lags": [2, 5], "guide": {"enabled": True}},
            "reward": {"progress": "geodesic", "heading_gated_by_speed": True},
        },
    ),
]
SCENARIOS = ["mission_1", "generalization_2", "validation/forest", "training_broad"]
EPISODES = 3


def merged(base: dict, overlay: dict) -> dict:
    out = dict(base)
    for k, v in overlay.items():
        out[k] = merged(out.get(k, {}), v) if isinstance(v, dict) else v
    return out


def controller(state: np.ndarray, k: int) -> tuple[float, float]:
    """Steers to the state's goal bearing (sin, cos at 1, 2), slowing in turns, with a wobble."""
    bearing = math.atan2(float(state[1]), float(state[2]))
    w = max(-1.0, min(1.0, 2.0 * bearing + 0.3 * math.sin(0.7 * k)))
    v = 0.9 * max(0.0, 1.0 - abs(bearing)) + 0.1 * math.cos(0.5 * k)
    return v, w


def episode_digest(s, seed: int, index: int, oracle=None) -> dict:
    """The episode under the goal-seeking controller, or under `oracle` (``sim.Oracle``: it flies
    to the goal, so the success path is covered too)."""
    s.reset(seed, index)
    if oracle is not None:
        oracle.reset(s)
    h = hashlib.sha256()
    k = 0
    while True:
        obs = s.observation()
        for key in ("depth", "lidar", "state"):
            h.update(np.ascontiguousarray(obs[key]).tobytes())
        if s.outcome != 0:
            break
        r = s.step(*(oracle.act(s) if oracle is not None else controller(obs["state"], k)))
        h.update(np.float64(r["reward"]).tobytes())
        h.update(bytes([r["outcome"]]))
        k += 1
    return {"seed": seed, "index": index, "steps": k, "outcome": s.outcome, "sha256": h.hexdigest()}


def main() -> None:
    out = Path(sys.argv[1])
    base = yaml.safe_load((REPO / "config/sim.yaml").read_text())
    records = []
    for name, overlay in CONFIGS:
        cfg = sim.parse_sim_config(yaml.safe_dump(merged(base, overlay)))
        for scenario in SCENARIOS:
            s = sim.Simulator(cfg, sim.load_scenario(str(REPO / "scenarios" / f"{scenario}.yaml")))
            oracle = sim.Oracle(cfg)
            for driver in ("controller", "oracle"):
                for seed in (0, 7):
                    for index in range(EPISODES):
                        d = episode_digest(s, seed, index, oracle if driver == "oracle" else None)
                        records.append(
                            {"config": name, "scenario": scenario, "driver": driver, **d}
                        )
    out.write_text(json.dumps({"configs": dict(CONFIGS), "episodes": records}, indent=1) + "\n")
    print(f"{len(records)} episodes -> {out}")


if __name__ == "__main__":
    main()
