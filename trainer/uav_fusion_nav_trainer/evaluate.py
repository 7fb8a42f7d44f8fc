"""``uav-fusion-eval``: success, collision, out-of-bounds and timeout rates of an exported model.

    uav-fusion-eval --model models/sacp_fusion --scenarios mission_1 generalization_2 \\
        --episodes 100 --seeds 0 1 2 --out results/sacp_fusion

Runs the deployment files themselves (``actor.pt``, ``depth_encoder.pt`` of the manifest) on the
C++ simulator in-process, deterministic policy, episodes ``0..episodes-1`` of each seed. Prints a
table (mean +- SD over seeds) and writes ``summary.json``. This is the in-process path; the full
evaluation harness (ROS-in-the-loop path, baselines, figures) is the Evaluation issue's.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import json  # noqa: E402
import sys  # noqa: E402
from collections.abc import Callable  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import torch  # noqa: E402

from .envs import OUTCOMES, UavFusionNavVecEnv  # noqa: E402

__all__ = ["evaluate_model", "main", "run_episodes", "torchscript_policy"]


def run_episodes(
    policy: Callable[[dict[str, np.ndarray]], np.ndarray],
    scenario: str,
    seed: int,
    episodes: int,
    num_envs: int = 8,
    sensors: str = "fusion",
    sim_config: str | None = None,
) -> dict[str, float]:
    """Episodes ``0..episodes-1`` of ``(scenario, seed)`` under ``policy`` (env obs -> actions in
    [-1, 1]); returns SR, CR, OR, TR (rates), ATS (mean decisions of successes) and mean return."""
    n = min(num_envs, episodes)
    env = UavFusionNavVecEnv(n, scenario=scenario, config=sim_config, sensors=sensors, seed=seed)
    obs, _ = env.reset(seed=seed)
    results: dict[int, tuple[int, int, float]] = {}
    while len(results) < episodes:
        obs, _, _, _, info = env.step(policy(obs))
        for i in np.flatnonzero(info["done"]):
            idx = int(info["episode_index"][i])
            if idx < episodes:
                results[idx] = (
                    int(info["outcome"][i]),
                    int(info["episode_steps"][i]),
                    float(info["episode_return"][i]),
                )
    env.close()
    out = np.array([results[i][0] for i in range(episodes)])
    steps = np.array([results[i][1] for i in range(episodes)])
    ok = out == OUTCOMES.index("success")
    return {
        "SR": float(ok.mean()),
        "CR": float((out == OUTCOMES.index("collision")).mean()),
        "OR": float((out == OUTCOMES.index("out_of_bounds")).mean()),
        "TR": float((out == OUTCOMES.index("timeout")).mean()),
        "ATS": float(steps[ok].mean()) if ok.any() else float("nan"),
        "return": float(np.mean([results[i][2] for i in range(episodes)])),
    }


def torchscript_policy(model_dir: Path) -> Callable[[dict[str, np.ndarray]], np.ndarray]:
    """The exported deployment files of ``model_dir`` as a batch policy (env obs -> actions)."""
    torch.set_num_threads(1)
    manifest = json.loads((Path(model_dir) / "manifest.json").read_text())
    actor = torch.jit.load(str(Path(model_dir) / manifest["files"]["actor"]))
    enc = manifest["files"].get("depth_encoder")
    encoder = torch.jit.load(str(Path(model_dir) / enc)) if enc else None

    @torch.no_grad()
    def policy(obs: dict[str, np.ndarray]) -> np.ndarray:
        lidar = torch.from_numpy(obs["lidar"])
        n = lidar.shape[0]
        feats = (
            encoder(torch.from_numpy(obs["depth"])) if encoder is not None else torch.zeros(n, 128)
        )
        if manifest["sensors"] == "depth":
            lidar = torch.zeros_like(lidar)
        return actor(lidar, feats, torch.from_numpy(obs["state"])).numpy()

    return policy


def evaluate_model(
    model_dir: Path, scenario: str, seed: int, episodes: int, num_envs: int = 8
) -> dict[str, float]:
    """Metrics of one (exported model, scenario, seed); see :func:`run_episodes`."""
    return run_episodes(torchscript_policy(model_dir), scenario, seed, episodes, num_envs)


def main(argv: list[str] | None = None) -> int:
    """Entry point."""
    p = argparse.ArgumentParser(prog="uav-fusion-eval", description=__doc__.split("\n")[0])
    p.add_argument("--model", type=Path, required=True, help="exported model directory")
    p.add_argument("--scenarios", nargs="+", default=["mission_1"])
    p.add_argument("--seeds", nargs="+", type=int, default=[0])
    p.add_argument("--episodes", type=int, default=100)
    p.add_argument("--out", type=Path, default=None, help="directory for summary.json")
    args = p.parse_args(argv)
    summary = {}
    print(f"model {args.model}, {args.episodes} episodes x seeds {args.seeds}")
    print(f"{'scenario':<18} {'SR %':>12} {'CR %':>12} {'OR %':>10} {'TR %':>12} {'ATS':>7}")
    for sc in args.scenarios:
        runs = [evaluate_model(args.model, sc, s, args.episodes) for s in args.seeds]
        agg = {
            k: (float(np.mean([r[k] for r in runs])), float(np.std([r[k] for r in runs])))
            for k in runs[0]
        }
        summary[sc] = {"per_seed": runs, "mean_sd": agg}
        cells = [f"{100 * agg[k][0]:.1f}+-{100 * agg[k][1]:.1f}" for k in ("SR", "CR", "OR", "TR")]
        print(
            f"{sc:<18} {cells[0]:>12} {cells[1]:>12} {cells[2]:>10} {cells[3]:>12} "
            f"{agg['ATS'][0]:>7.1f}"
        )
    if args.out:
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / "summary.json").write_text(json.dumps(summary, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
