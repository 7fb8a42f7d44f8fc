"""Self-supervised pre-training of the depth CNN, so SAC-P can train on frozen 128-d features.

Why: on two CPU cores the CNN's forward and backward pass would dominate every SAC update (the
actor and both critics would each run it on 4 x 64 x 64 stacks). Pre-training the paper's
:class:`~uav_fusion_nav_trainer.networks.DepthEncoder` once as the encoder of an autoencoder on
simulator depth stacks, then freezing it, lets the replay buffer hold 128 floats per observation
instead of 16 KB and makes each update an MLP update. The deployed pipeline is unchanged: the
depth_encoder nodelet runs this CNN and the policy nodelet reads its features.

Data: depth stacks from the training scenario under a smooth random policy (forward speed in
[0.3, 1] m/s, a random-walk yaw rate), so the frames show obstacles at all ranges and bearings.
Objective: reconstruct all four frames from the 128-d code (MSE), reported on a held-out 10 %.

Feature standardisation: the encoder's FC output is linear (no ReLU). After training,
:func:`fit_feature_stats` runs the frozen encoder over *all* collected stacks (training and
held-out split: the statistics describe the encoder on the simulator's depth distribution and
are not fitted by gradient, so nothing leaks into the held-out MSE) and stores each unit's mean
and std (population std, floored at ``MIN_FEATURE_STD`` = 1e-3 raw-feature units) in the
encoder's ``feature_mean``/``feature_std`` buffers: the features that SAC-P reads, that
``encoder.pt`` holds and that the exported TorchScript ``depth_encoder.pt`` computes then have
mean 0 and std 1 per unit on those stacks (the earlier ReLU features had 74 of 128 units always
zero and an L2 norm near 66, against near 11 for the LiDAR bins and 1.5 for the state).

The decoder reads the **raw** (pre-standardisation) code, ``encoder.raw_features``: the
statistics exist only once the encoder is trained, so the decoder can only have learned on the
raw code (during training the buffers are the identity anyway, so this changes nothing there),
and the held-out MSE after the statistics are stored must still evaluate that same mapping.
The decoder is discarded after pre-training.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn
from tqdm import tqdm

from .envs import UavFusionNavVecEnv
from .networks import DEPTH_SHAPE, FEATURE_DIM, DepthEncoder

__all__ = [
    "MIN_FEATURE_STD",
    "apply_to_stacks",
    "DepthDecoder",
    "PretrainConfig",
    "collect_depth",
    "fit_feature_stats",
    "pretrain_encoder",
]

MIN_FEATURE_STD = 1e-3  #: floor of the stored per-unit std (raw-feature units)


@dataclass
class PretrainConfig:
    """Encoder pre-training settings (trainer/configs/*.yaml, section ``encoder``)."""

    samples: int = 20_000  #: depth stacks collected
    iterations: int = 800  #: gradient steps
    batch_size: int = 64
    lr: float = 1e-3
    num_envs: int = 8
    scenario: str = "training"


class DepthDecoder(nn.Module):
    """128-d code -> 4 x 64 x 64 stack (only used for pre-training)."""

    def __init__(self, code_dim: int = FEATURE_DIM, out_channels: int = DEPTH_SHAPE[0]) -> None:
        """Linear to 64 x 8 x 8, then three stride-2 transposed convolutions to 64 x 64."""
        super().__init__()
        self.fc = nn.Linear(code_dim, 64 * 8 * 8)
        self.up1 = nn.ConvTranspose2d(64, 32, 4, stride=2, padding=1)
        self.up2 = nn.ConvTranspose2d(32, 16, 4, stride=2, padding=1)
        self.up3 = nn.ConvTranspose2d(16, out_channels, 4, stride=2, padding=1)

    def forward(self, code: torch.Tensor) -> torch.Tensor:
        """``[B, 128]`` -> ``[B, 4, 64, 64]`` in (0, 1)."""
        x = F.relu(self.fc(code)).view(-1, 64, 8, 8)
        x = F.relu(self.up1(x))
        x = F.relu(self.up2(x))
        return torch.sigmoid(self.up3(x))


def collect_depth(
    samples: int, seed: int, num_envs: int = 8, scenario: str = "training"
) -> np.ndarray:
    """``samples`` depth stacks (uint8, value * 255) under a smooth random policy."""
    env = UavFusionNavVecEnv(num_envs, scenario=scenario, sensors="depth", seed=seed)
    rng = np.random.default_rng(seed)
    obs, _ = env.reset(seed=seed)
    out = np.empty((samples, *obs["depth"].shape[1:]), np.uint8)
    w = np.zeros(num_envs, np.float32)
    n = 0
    while n < samples:
        w = np.clip(0.8 * w + 0.5 * rng.standard_normal(num_envs), -1, 1).astype(np.float32)
        v = rng.uniform(0.3, 1.0, num_envs).astype(np.float32)
        obs, *_ = env.step(np.stack([v, w], axis=1))
        k = min(num_envs, samples - n)
        out[n : n + k] = np.rint(obs["depth"][:k] * 255.0).astype(np.uint8)
        n += k
    env.close()
    return out


@torch.no_grad()
def apply_to_stacks(
    fn: Callable[[torch.Tensor], torch.Tensor], stacks: np.ndarray, batch_size: int = 256
) -> torch.Tensor:
    """``fn`` (an encoder, or its ``raw_features``) on uint8 depth stacks ``[N, 4, 64, 64]``
    (value * 255, as :func:`collect_depth` returns them), ``batch_size`` at a time: ``[N, 128]``."""
    return torch.cat(
        [
            fn(torch.from_numpy(stacks[i : i + batch_size].astype(np.float32) / 255))
            for i in range(0, len(stacks), batch_size)
        ]
    )


@torch.no_grad()
def fit_feature_stats(
    encoder: DepthEncoder,
    stacks: np.ndarray,
    batch_size: int = 256,
    min_std: float = MIN_FEATURE_STD,
) -> dict[str, float]:
    """Standardise ``encoder``'s features on ``stacks``; returns a summary of the statistics.

    ``stacks``: uint8 depth stacks ``[N, 4, 64, 64]`` (value * 255, as :func:`collect_depth`
    returns them). Runs ``encoder.raw_features`` in eval mode, computes the per-unit mean and
    population std in float64 and stores them (std floored at ``min_std``) in the encoder's
    ``feature_mean``/``feature_std`` buffers, so that ``encoder(stacks / 255)`` has mean 0 and
    std 1 per unit (units whose std was floored: std below 1).
    """
    if len(stacks) < 2:
        raise ValueError("feature statistics need at least 2 depth stacks")
    was_training = encoder.training
    encoder.eval()
    raw = apply_to_stacks(encoder.raw_features, stacks, batch_size).double()
    encoder.train(was_training)
    mean, std = raw.mean(0), raw.std(0, unbiased=False)
    floored = encoder.set_feature_stats(mean.float(), std.float(), min_std)
    norm = raw.norm(dim=1)
    return {
        "feature_samples": float(len(stacks)),
        "feature_raw_l2_norm_mean": float(norm.mean()),  # before standardisation
        "feature_raw_std_min": float(std.min()),
        "feature_raw_std_max": float(std.max()),
        "feature_raw_abs_mean_max": float(mean.abs().max()),
        "feature_std_floored_units": float(floored),
    }


def pretrain_encoder(
    cfg: PretrainConfig,
    seed: int,
    out_dir: Path,
    show_progress: bool = True,
    data: np.ndarray | None = None,
) -> tuple[DepthEncoder, dict[str, float]]:
    """Collects data, trains the autoencoder, standardises the features, saves ``encoder.pt``.

    ``data``: uint8 depth stacks to use instead of collecting ``cfg.samples`` new ones (tests).
    Writes ``encoder.pt`` (the state dict, with ``feature_mean``/``feature_std``) and
    ``encoder_metrics.json``.
    """
    torch.manual_seed(seed)
    t0 = time.monotonic()
    if data is None:
        data = collect_depth(cfg.samples, seed, cfg.num_envs, cfg.scenario)
    t_collect = time.monotonic() - t0
    rng = np.random.default_rng(seed)
    perm = rng.permutation(len(data))
    n_val = max(1, len(data) // 10)
    val = torch.from_numpy(data[perm[:n_val]].astype(np.float32) / 255.0)
    train = data[perm[n_val:]]
    encoder, decoder = DepthEncoder(), DepthDecoder()
    params = list(encoder.parameters()) + list(decoder.parameters())
    opt = torch.optim.Adam(params, lr=cfg.lr)
    bar = tqdm(range(cfg.iterations), desc="encoder pre-training", disable=not show_progress)
    loss_ema = None
    for _ in bar:
        idx = rng.integers(0, len(train), cfg.batch_size)
        x = torch.from_numpy(train[idx].astype(np.float32) / 255.0)
        loss = F.mse_loss(decoder(encoder.raw_features(x)), x)  # raw code: see module docs
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
        loss_ema = float(loss) if loss_ema is None else 0.98 * loss_ema + 0.02 * float(loss)
        bar.set_postfix(mse=f"{loss_ema:.4f}")
    encoder.eval()
    with torch.no_grad():
        val_mse = float(
            np.mean(
                [
                    F.mse_loss(decoder(encoder.raw_features(b)), b).item()
                    for b in torch.split(val, 256)
                ]
            )
        )
    feature_stats = fit_feature_stats(encoder, data)
    baseline = float(((val - val.mean(0, keepdim=True)) ** 2).mean())  # predict the mean stack
    metrics = {
        "val_mse": val_mse,
        "val_mse_mean_predictor": baseline,
        "samples": float(len(data)),
        **feature_stats,
        "collect_s": t_collect,
        "total_s": time.monotonic() - t0,
    }
    out_dir.mkdir(parents=True, exist_ok=True)
    torch.save(encoder.state_dict(), out_dir / "encoder.pt")
    (out_dir / "encoder_metrics.json").write_text(
        json.dumps({"config": asdict(cfg), "seed": seed, **metrics}, indent=2)
    )
    return encoder, metrics
