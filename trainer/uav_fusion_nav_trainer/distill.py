"""A cheaper depth encoder for an exported model: distil its CNN, keep its actor.

Why: the paper's depth CNN (:class:`~uav_fusion_nav_trainer.networks.DepthEncoder`, 13.5 M
multiply-adds) is the longest link of a decision's chain in the ROS pipeline (the depth_encoder
nodelet, docs/nodelets.md), and a model's actor was trained on that CNN's frozen, standardised
features. A :class:`~uav_fusion_nav_trainer.networks.CompactDepthEncoder` fitted to reproduce
those features can replace it without retraining the actor: the model keeps its policy and its
observation, and only the depth encoder's file changes.

Data: depth stacks of the teacher model's own training scenario (never an evaluation scenario),
half of them flown by the teacher's policy with Gaussian action noise (the states the deployed
policy meets, and their neighbours), half by the encoder pre-training's smooth random policy
(:func:`~uav_fusion_nav_trainer.encoder_pretrain.collect_depth`: obstacles at all ranges and
bearings). The last 10 % of each collection is held out.

Objective: mean squared error between the student's output and the teacher's features (already
standardised: mean 0, std 1 per unit on the pre-training data), Adam with a cosine learning-rate
decay. Reported on the held-out stacks: the feature error (MSE, R^2) and what the actor does with
it: the mean |change| of the actor's deterministic action when it reads the student's features
instead of the teacher's, beside the change when the depth features are zeroed (how much the
actor listens to the depth camera at all). The success rates that decide whether the distilled
model is as good are the evaluation harness's (``uav-fusion-eval``), on layouts that were not
trained on; docs/training.md has the figures.

Run::

    uav-fusion-distill --model models/sacp_fusion --out models/sacp_fusion_compact
"""

from __future__ import annotations

import argparse
import copy
import hashlib
import json
import math
import os
import shutil
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch
import torch.nn.functional as F
from tqdm import tqdm

from .encoder_pretrain import apply_to_stacks, collect_depth
from .envs import UavFusionNavVecEnv
from .evaluate import torchscript_policy
from .export import _check_roundtrip
from .harness import parse_method, sim_config_for
from .networks import (
    DEPTH_SHAPE,
    CompactDepthEncoder,
    DepthEncoder,
    ExportableDepthEncoder,
    conv_macs,
)
from .records import strict_json

__all__ = ["DistillConfig", "collect_policy_stacks", "distill_encoder", "main"]

HELD_OUT = 0.1  #: share of each collection held out (its last stacks: later episodes)


@dataclass
class DistillConfig:
    """Distillation settings (the CLI's options)."""

    channels: tuple[int, int] = (16, 16)  #: the student's two convolutions' output channels
    samples: int = 60_000  #: depth stacks collected in all
    policy_fraction: float = 0.5  #: share of them flown by the teacher's policy
    action_noise: float = 0.3  #: std of the Gaussian noise on the teacher's actions ([-1, 1] units)
    scenario: str = "training_broad"  #: where the stacks are collected (a training scenario)
    iterations: int = 3_000  #: gradient steps
    batch_size: int = 256
    lr: float = 1e-3  #: Adam's initial learning rate, decayed to 0 on a cosine
    num_envs: int = 8
    seed: int = 0
    threads: int = field(default_factory=lambda: os.cpu_count() or 1)  #: torch's, for training

    def validate(self) -> None:
        """Raises ValueError naming the first invalid setting."""
        checks = {
            "channels": len(self.channels) == 2 and min(self.channels) >= 1,
            "samples": self.samples >= 100,
            "policy_fraction": 0.0 <= self.policy_fraction <= 1.0,
            "action_noise": self.action_noise >= 0.0,
            "iterations": self.iterations >= 1,
            "batch_size": self.batch_size >= 1,
            "lr": self.lr > 0.0,
            "num_envs": self.num_envs >= 1,
            "threads": self.threads >= 1,
        }
        bad = [k for k, ok in checks.items() if not ok]
        if bad:
            raise ValueError(f"invalid distillation setting {bad[0]}: {getattr(self, bad[0])!r}")


def collect_policy_stacks(
    model_dir: Path,
    samples: int,
    seed: int,
    num_envs: int = 8,
    scenario: str = "training_broad",
    action_noise: float = 0.3,
    show_progress: bool = True,
) -> dict[str, np.ndarray]:
    """``samples`` observations of ``scenario`` flown by ``model_dir``'s policy plus Gaussian
    action noise, in the model's own observation (``sim_config_for``): ``depth`` as uint8
    (value * 255, as :func:`~.encoder_pretrain.collect_depth`), ``lidar`` and ``state`` float32.
    """
    method = parse_method(str(model_dir))
    env = UavFusionNavVecEnv(
        num_envs,
        scenario=scenario,
        config=sim_config_for(method, None),
        sensors="fusion",
        seed=seed,
    )
    policy = torchscript_policy(Path(model_dir))
    rng = np.random.default_rng(seed)
    obs, _ = env.reset(seed=seed)
    out = {
        "depth": np.empty((samples, *obs["depth"].shape[1:]), np.uint8),
        "lidar": np.empty((samples, obs["lidar"].shape[1]), np.float32),
        "state": np.empty((samples, obs["state"].shape[1]), np.float32),
    }
    n = 0
    with tqdm(total=samples, desc="stacks flown by the policy", disable=not show_progress) as bar:
        while n < samples:
            k = min(num_envs, samples - n)
            out["depth"][n : n + k] = np.rint(obs["depth"][:k] * 255.0).astype(np.uint8)
            out["lidar"][n : n + k] = obs["lidar"][:k]
            out["state"][n : n + k] = obs["state"][:k]
            a = policy(obs) + action_noise * rng.standard_normal((num_envs, 2))
            obs, *_ = env.step(np.clip(a, -1.0, 1.0).astype(np.float32))
            n += k
            bar.update(k)
    env.close()
    return out


def _split(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Indices of the first 90 % and the held-out last 10 % of a collection of ``n``."""
    cut = n - max(1, int(round(n * HELD_OUT)))
    return np.arange(cut), np.arange(cut, n)


def distill_encoder(
    model_dir: Path, out_dir: Path, cfg: DistillConfig, show_progress: bool = True
) -> dict[str, Any]:
    """Distils ``model_dir``'s depth encoder into a :class:`CompactDepthEncoder` and writes a
    complete model directory ``out_dir`` (the teacher's actor, the student's
    ``depth_encoder.pt``, a manifest with a new ``model_id`` and the distillation's record).
    Returns that record."""
    cfg.validate()
    model_dir, out_dir = Path(model_dir), Path(out_dir)
    manifest = json.loads((model_dir / "manifest.json").read_text())
    enc_file = manifest["files"].get("depth_encoder")
    if manifest.get("sensors") != "fusion" or not enc_file:
        raise ValueError(
            f"{model_dir}: distillation needs a fusion model with a depth encoder (sensors "
            f"{manifest.get('sensors')!r})"
        )
    if out_dir.resolve() == model_dir.resolve():
        raise ValueError(f"--out {out_dir} is the teacher's own directory")
    depth_shape = tuple(manifest["inputs"]["depth_encoder"][0]["shape"][1:])
    if depth_shape != DEPTH_SHAPE:
        raise ValueError(f"{model_dir}: depth input {depth_shape}, the student takes {DEPTH_SHAPE}")
    torch.manual_seed(cfg.seed)
    t0 = time.monotonic()
    n_policy = int(round(cfg.samples * cfg.policy_fraction))
    flown = (
        collect_policy_stacks(
            model_dir,
            n_policy,
            cfg.seed,
            cfg.num_envs,
            cfg.scenario,
            cfg.action_noise,
            show_progress,
        )
        if n_policy
        else None
    )
    random_stacks = (
        collect_depth(cfg.samples - n_policy, cfg.seed + 1, cfg.num_envs, cfg.scenario)
        if cfg.samples > n_policy
        else np.empty((0, *DEPTH_SHAPE), np.uint8)
    )
    t_collect = time.monotonic() - t0

    teacher = torch.jit.load(str(model_dir / enc_file)).eval()
    parts = [flown["depth"]] if flown is not None else []
    parts.append(random_stacks)
    train_idx, val_idx, offset = [], [], 0
    for p in parts:
        tr, va = _split(len(p)) if len(p) else (np.arange(0), np.arange(0))
        train_idx.append(tr + offset)
        val_idx.append(va + offset)
        offset += len(p)
    stacks = np.concatenate(parts)
    target = apply_to_stacks(teacher, stacks, 512)
    train_i, val_i = np.concatenate(train_idx), np.concatenate(val_idx)

    torch.set_num_threads(cfg.threads)  # torchscript_policy set one (the harness's timing rule)
    student = CompactDepthEncoder(cfg.channels)
    opt = torch.optim.Adam(student.parameters(), lr=cfg.lr)
    sched = torch.optim.lr_scheduler.LambdaLR(
        opt, lambda i: 0.5 * (1.0 + math.cos(math.pi * min(i, cfg.iterations) / cfg.iterations))
    )
    rng = np.random.default_rng(cfg.seed)
    bar = tqdm(
        range(cfg.iterations), desc="distilling the depth encoder", disable=not show_progress
    )
    loss_ema = None
    for _ in bar:
        idx = train_i[rng.integers(0, len(train_i), cfg.batch_size)]
        x = torch.from_numpy(stacks[idx].astype(np.float32) / 255.0)
        loss = F.mse_loss(student(x), target[idx])
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
        sched.step()
        loss_ema = float(loss) if loss_ema is None else 0.98 * loss_ema + 0.02 * float(loss)
        bar.set_postfix(mse=f"{loss_ema:.4f}")
    student.eval()
    t_train = time.monotonic() - t0 - t_collect

    pred = apply_to_stacks(student, stacks[val_i], 512)
    err = ((pred - target[val_i]) ** 2).mean(0)
    var = target[val_i].var(0, unbiased=False)
    metrics: dict[str, Any] = {
        "held_out_stacks": len(val_i),
        "feature_mse": float(err.mean()),
        "feature_r2": float(1.0 - err.sum() / var.sum()),
        "feature_r2_worst_unit": float((1.0 - err / var.clamp_min(1e-12)).min()),
    }
    if flown is not None:  # what the actor does with the student's features
        actor = torch.jit.load(str(model_dir / manifest["files"]["actor"])).eval()
        va = val_idx[0]
        lidar = torch.from_numpy(flown["lidar"][va])
        state = torch.from_numpy(flown["state"][va])
        with torch.no_grad():
            a_t = actor(lidar, target[va], state)
            a_s = actor(lidar, pred[: len(va)], state)
            a_0 = actor(lidar, torch.zeros_like(target[va]), state)
        metrics["action_change_mean_abs"] = [float(x) for x in (a_s - a_t).abs().mean(0)]
        metrics["action_change_p99_abs"] = [
            float(x) for x in torch.quantile((a_s - a_t).abs(), 0.99, dim=0)
        ]
        metrics["action_change_depth_zeroed_mean_abs"] = [
            float(x) for x in (a_0 - a_t).abs().mean(0)
        ]

    out_dir.mkdir(parents=True, exist_ok=True)
    diff = _check_roundtrip(
        ExportableDepthEncoder(student),
        out_dir / "depth_encoder.pt",
        (torch.rand(2, *DEPTH_SHAPE),),
    )
    shutil.copy2(model_dir / manifest["files"]["actor"], out_dir / "actor.pt")
    # the teacher's record if it was distilled itself, else the paper's CNN that export writes
    teacher_macs = manifest.get("depth_encoder", {}).get("macs") or conv_macs(DepthEncoder())
    record = {
        "distilled_from": manifest["model_id"],
        "architecture": "CompactDepthEncoder",
        "channels": list(student.channels),
        "macs": conv_macs(student),
        "parameters": sum(p.numel() for p in student.parameters()),
        "teacher_macs": teacher_macs,
        "config": {k: v for k, v in asdict(cfg).items() if k != "threads"},
        "metrics": metrics,
        "collect_s": round(t_collect, 1),
        "train_s": round(t_train, 1),
    }
    digest = hashlib.sha256(
        (manifest["model_id"] + json.dumps(record["config"], sort_keys=True)).encode()
    ).hexdigest()[:8]
    out_manifest = copy.deepcopy(manifest)
    out_manifest["model_id"] = (
        f"{manifest['model_id']}_distilled_c{student.channels[0]}x{student.channels[1]}_{digest}"
    )
    out_manifest["files"] = {"actor": "actor.pt", "depth_encoder": "depth_encoder.pt"}
    out_manifest["depth_encoder"] = record
    out_manifest["exported_at"] = time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())
    out_manifest["torch_version"] = torch.__version__
    out_manifest.setdefault("roundtrip_max_abs_diff", {})["depth_encoder"] = diff
    (out_dir / "manifest.json").write_text(strict_json(out_manifest, indent=2) + "\n")
    return record


def main(argv: list[str] | None = None) -> int:
    """``uav-fusion-distill``: the command line of :func:`distill_encoder`."""
    d = DistillConfig()
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--model", required=True, type=Path, help="the exported (teacher) model dir")
    p.add_argument("--out", required=True, type=Path, help="the distilled model dir to write")
    p.add_argument("--channels", type=int, nargs=2, default=list(d.channels), metavar=("C1", "C2"))
    p.add_argument("--samples", type=int, default=d.samples, help="depth stacks collected")
    p.add_argument("--policy-fraction", type=float, default=d.policy_fraction)
    p.add_argument("--action-noise", type=float, default=d.action_noise)
    p.add_argument("--scenario", default=d.scenario, help="a training scenario")
    p.add_argument("--iterations", type=int, default=d.iterations)
    p.add_argument("--batch-size", type=int, default=d.batch_size)
    p.add_argument("--lr", type=float, default=d.lr)
    p.add_argument("--num-envs", type=int, default=d.num_envs)
    p.add_argument("--seed", type=int, default=d.seed)
    p.add_argument("--threads", type=int, default=d.threads, help="torch threads for training")
    p.add_argument("--no-progress", action="store_true")
    a = p.parse_args(argv)
    cfg = DistillConfig(
        channels=tuple(a.channels),
        samples=a.samples,
        policy_fraction=a.policy_fraction,
        action_noise=a.action_noise,
        scenario=a.scenario,
        iterations=a.iterations,
        batch_size=a.batch_size,
        lr=a.lr,
        num_envs=a.num_envs,
        seed=a.seed,
        threads=a.threads,
    )
    try:
        record = distill_encoder(a.model, a.out, cfg, show_progress=not a.no_progress)
    except (ValueError, FileNotFoundError) as e:
        p.error(str(e))
    m = record["metrics"]
    print(
        f"{a.out}: CompactDepthEncoder {record['channels']} ({record['macs'] / 1e6:.2f} M "
        f"multiply-adds), distilled from {record['distilled_from']} on {cfg.samples} stacks of "
        f"{cfg.scenario}: held-out feature R^2 {m['feature_r2']:.3f} (MSE {m['feature_mse']:.4f})"
    )
    if "action_change_mean_abs" in m:
        print(
            "  actor's action change, mean |da| (v, w): with the student's features "
            f"{m['action_change_mean_abs'][0]:.4f}, {m['action_change_mean_abs'][1]:.4f}; "
            f"with the depth features zeroed {m['action_change_depth_zeroed_mean_abs'][0]:.4f}, "
            f"{m['action_change_depth_zeroed_mean_abs'][1]:.4f}"
        )
    print(
        f"  next: uav-fusion-eval --methods {a.model} {a.out} --scenarios validation/forest "
        "validation/baffles validation/warehouse --seeds 0 --episodes 100"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
