"""Batched evaluation helpers: the training loop's held-out evaluation (:func:`run_episodes`)
and an exported model as a batch policy (:func:`torchscript_policy`). The evaluation harness
(``uav-fusion-eval``) is :mod:`uav_fusion_nav_trainer.harness`, the metrics
:mod:`uav_fusion_nav_trainer.records`.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import numpy as np
import torch

from .envs import OUTCOMES, UavFusionNavVecEnv
from .records import outcome_metrics

__all__ = ["run_episodes", "torchscript_policy"]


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
    eps = [results[i] for i in range(episodes)]
    return outcome_metrics(
        [OUTCOMES[o] for o, _, _ in eps], [s for _, s, _ in eps], [r for _, _, r in eps]
    )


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
