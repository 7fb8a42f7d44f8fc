"""The one definition of the networks that training, export and tests use (paper section 3.3).

Observation (a dict of float32 tensors, batch first):

- ``"depth"``: ``[B, 4, 64, 64]``, four consecutive normalised depth frames, or
  ``"depth_features"``: ``[B, 128]``, the output of a frozen :class:`DepthEncoder` (linear
  features standardised per unit by the encoder's ``feature_mean``/``feature_std`` buffers);
- ``"lidar"``: ``[B, 128]`` down-sampled, normalised ranges (``[B, K * 128]`` with K LiDAR
  frames, ``observation.lidar_frames`` of the sim config: the K latest scans, oldest first);
- ``"state"``: ``[B, 5]`` = ``[d, sin(theta_diff), cos(theta_diff), v, w]``.

:class:`FusionEncoder` maps each branch to 128 features and concatenates them in the fixed order
``[lidar, depth, state]``; the ``sensors`` option drops the lidar or the depth branch (the paper's
sensor ablation). Actors and critics each own an encoder (no sharing between actor and critic,
as Stable-Baselines3's SAC does by default; the two Q heads of a :class:`Critic` share its one
encoder, as SB3's ``ContinuousCritic`` does).

Actions are in ``[-1, 1]^2`` (normalised ``[v, w]``; the paper's ``v_max = w_max = 1``); the
squashed-Gaussian :class:`Actor` maps its Gaussian sample ``u`` to ``clamp(g tanh(u), -1, 1)``
with an action gain ``g >= 1`` (``g = 1``: the paper's plain ``tanh(u)``).
Every module here compiles with ``torch.jit.script``; :class:`ExportableActor` and
:class:`ExportableDepthEncoder` are the plain-tensor entry points the LibTorch nodelets load.
"""

import copy
import functools
import math
import warnings
from typing import Optional

import torch
import torch.nn.functional as F
from torch import nn

__all__ = [
    "ACTION_DIM",
    "DEPTH_SHAPE",
    "EXPORTED_METHODS",
    "FEATURE_DIM",
    "LIDAR_DIM",
    "LOG_STD_MAX",
    "LOG_STD_MIN",
    "SENSORS",
    "STATE_DIM",
    "Actor",
    "CompactDepthEncoder",
    "Critic",
    "DepthEncoder",
    "DeterministicActor",
    "ExportableActor",
    "ExportableDepthEncoder",
    "FusionEncoder",
    "LidarEncoder",
    "PPOActor",
    "StateEncoder",
    "ValueFunction",
    "conv_macs",
    "count_parameters",
    "lidar_free_travel",
    "mlp",
    "orthogonal_init",
    "soft_update",
    "squash_action",
    "tanh_gaussian_log_prob",
    "to_torchscript",
]

DEPTH_SHAPE = (4, 64, 64)  #: depth stack: frames, height, width
LIDAR_DIM = 128  #: down-sampled LiDAR beams
STATE_DIM = 5  #: [d, sin(theta_diff), cos(theta_diff), v, w]; + 2 per track lag (sim config)

#: the algorithms whose networks take a LiDAR history and a longer state (Actor, Critic)
MEMORY_ALGOS = ("sacp", "sac")


def require_memory_support(algo: str, lidar_frames: int, state_dim: int, where: str = "") -> None:
    """Raises ValueError unless ``algo``'s networks can read this observation: a LiDAR history
    (``observation.lidar_frames`` > 1) or a state longer than the paper's 5 (the track memory)
    are built for SAC-P and SAC only (TD3, DDPG and PPO have the paper's inputs). The trainer
    checks it before training and the exporter before exporting, with one message."""
    if (lidar_frames != 1 or state_dim != STATE_DIM) and algo not in MEMORY_ALGOS:
        raise ValueError(
            f"{where}observation.lidar_frames {lidar_frames}, state of {state_dim} floats: the "
            f"LiDAR history and the track memory are built for sacp and sac only, not {algo}"
        )


FEATURE_DIM = 128  #: width of each encoder branch's output
ACTION_DIM = 2  #: [v, w], normalised to [-1, 1]
LOG_STD_MIN = -20.0
LOG_STD_MAX = 2.0
#: the observation's branches: the paper's fusion and its two ablations, and "state" (the state
#: vector alone: standard control tasks such as Pendulum-v1, where the trainer's algorithms are
#: checked against Stable-Baselines3's, :mod:`.reference`)
SENSORS = ("fusion", "depth", "lidar", "state")


def mlp(in_dim: int, hidden: tuple[int, ...], out_dim: int | None = None) -> nn.Sequential:
    """Linear + ReLU layers of widths ``hidden``, then an optional linear output of ``out_dim``."""
    layers: list[nn.Module] = []
    d = in_dim
    for h in hidden:
        layers += [nn.Linear(d, h), nn.ReLU()]
        d = h
    if out_dim is not None:
        layers.append(nn.Linear(d, out_dim))
    return nn.Sequential(*layers)


@torch.no_grad()
def soft_update(net: nn.Module, target: nn.Module, tau: float) -> None:
    """EMA target update ``theta' <- tau theta + (1 - tau) theta'`` (SAC-P, TD3, DDPG)."""
    for p, pt in zip(net.parameters(), target.parameters(), strict=True):
        pt.mul_(1.0 - tau).add_(p, alpha=tau)


def count_parameters(module: nn.Module, trainable_only: bool = True) -> int:
    """Number of (trainable) parameters of ``module``."""
    return sum(p.numel() for p in module.parameters() if p.requires_grad or not trainable_only)


class _ResidualBlock(nn.Module):
    """Two 3x3 convs (stride 1, padding 1) with an identity skip: relu(x + c2(relu(c1(x))))."""

    def __init__(self, channels: int) -> None:
        super().__init__()
        self.conv1 = nn.Conv2d(channels, channels, 3, stride=1, padding=1)
        self.conv2 = nn.Conv2d(channels, channels, 3, stride=1, padding=1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return F.relu(x + self.conv2(F.relu(self.conv1(x))))


class DepthEncoder(nn.Module):
    """The paper's CNN: a 4 x 64 x 64 depth stack -> 128 standardised, linear features.

    The paper's "4 x 3 kernels, stride 2, padding (2, 1)" is read as ``kernel_size=(4, 3)``
    (height 4, width 3) with ``padding=(2, 1)`` (height 2, width 1). Feature maps (C x H x W)::

        input                    4 x 64 x 64
        conv (4,3)/2 pad (2,1)  32 x 33 x 32   + ReLU
        conv (4,3)/2 pad (2,1)  64 x 17 x 16   + ReLU
        avg pool 2x2            64 x  8 x  8   (floor: the 17th row is dropped)
        residual block (3x3 x2) 64 x  8 x  8   relu(x + conv(relu(conv(x))))
        flatten -> FC (linear)  128            raw features, see raw_features()
        (f - feature_mean) / feature_std       128  what forward() returns

    The paper states 16 x 16 after the second convolution; a (4, 3) kernel with padding (2, 1)
    gives 17 x 16, and the 2x2 pooling brings both readings to the stated 8 x 8. The FC input
    size is taken from a dummy forward, not hard-coded.

    Output: unlike the LiDAR and state branches, the FC output has **no ReLU** (a final ReLU left
    74 of 128 units of the pre-trained encoder always zero) and is standardised per unit by the
    registered buffers ``feature_mean`` and ``feature_std`` (shape ``[out_dim]``, in units of the
    raw features; defaults 0 and 1, so an untrained encoder's output is its raw FC output). The
    pre-training (:mod:`.encoder_pretrain`) fits them on its depth stacks so each feature has mean
    0 and std 1 there. Being buffers they are in the state dict (``encoder.pt``) and are baked
    into the TorchScript export, so training and the C++ depth_encoder nodelet compute the same
    features. Loading a state dict without them (an ``encoder.pt`` from before this change,
    trained with the output ReLU) raises unless ``strict=False``; see :meth:`load_state_dict`.
    """

    #: buffers every state dict of this module holds since the features are standardised
    _STAT_BUFFERS = ("feature_mean", "feature_std")

    def __init__(self, in_shape: tuple[int, int, int] = DEPTH_SHAPE, out_dim: int = FEATURE_DIM):
        """Build the CNN for inputs of ``in_shape`` (C, H, W) and ``out_dim`` output features."""
        super().__init__()
        c = in_shape[0]
        self.conv1 = nn.Conv2d(c, 32, kernel_size=(4, 3), stride=2, padding=(2, 1))
        self.conv2 = nn.Conv2d(32, 64, kernel_size=(4, 3), stride=2, padding=(2, 1))
        self.pool = nn.AvgPool2d(2)
        self.res = _ResidualBlock(64)
        with torch.no_grad():
            n_flat = self._conv_features(torch.zeros(1, *in_shape)).shape[1]
        self.fc = nn.Linear(n_flat, out_dim)
        # per-unit standardisation of the raw FC output (raw-feature units); identity by default
        self.register_buffer("feature_mean", torch.zeros(out_dim))
        self.register_buffer("feature_std", torch.ones(out_dim))
        self.in_shape = tuple(in_shape)
        self.flat_dim = int(n_flat)
        self.out_dim = int(out_dim)

    def _conv_features(self, depth: torch.Tensor) -> torch.Tensor:
        x = F.relu(self.conv1(depth))
        x = F.relu(self.conv2(x))
        x = self.res(self.pool(x))
        return torch.flatten(x, 1)

    @torch.jit.export
    def raw_features(self, depth: torch.Tensor) -> torch.Tensor:
        """``[B, 4, 64, 64]`` -> ``[B, 128]`` linear FC output, before standardisation."""
        return self.fc(self._conv_features(depth))

    def forward(self, depth: torch.Tensor) -> torch.Tensor:
        """``[B, 4, 64, 64]`` -> ``[B, 128]`` = ``(raw_features - feature_mean) / feature_std``."""
        return (self.raw_features(depth) - self.feature_mean) / self.feature_std

    @torch.no_grad()
    def set_feature_stats(
        self, mean: torch.Tensor, std: torch.Tensor, min_std: float = 1e-3
    ) -> int:
        """Store per-unit ``mean`` and ``std`` (raw-feature units) of the raw features.

        ``std`` is floored at ``min_std`` so a (near-)constant unit is not blown up into noise.
        Returns the number of units whose std was floored.
        """
        mean = torch.as_tensor(mean, dtype=self.feature_mean.dtype).reshape(self.out_dim)
        std = torch.as_tensor(std, dtype=self.feature_std.dtype).reshape(self.out_dim)
        if not (bool(torch.isfinite(mean).all()) and bool(torch.isfinite(std).all())):
            raise ValueError("feature statistics must be finite")
        self.feature_mean.copy_(mean)
        self.feature_std.copy_(torch.clamp(std, min=min_std))
        return int((std < min_std).sum())

    def load_state_dict(self, state_dict, strict: bool = True):
        """``nn.Module.load_state_dict``, with an explicit answer for pre-standardisation files.

        A state dict without ``feature_mean``/``feature_std`` is an ``encoder.pt`` from before
        the features were standardised; it was trained with a ReLU on the FC output, which this
        module no longer has, so its features would not be the ones that run's actor saw.
        ``strict=True`` (the default; train.py and export.py load ``encoder.pt`` this way) raises
        a ``RuntimeError`` saying so. ``strict=False`` loads the weights, keeps the buffers as
        they are (defaults: mean 0, std 1, i.e. raw linear features) and warns. (Nested in an
        end-to-end :class:`Actor`, such a state dict fails with PyTorch's plain "Missing key(s)"
        error instead.)
        """
        missing = [n for n in self._STAT_BUFFERS if n not in state_dict]
        if missing:
            msg = (
                f"DepthEncoder state dict lacks {missing}: it is an encoder.pt from before the "
                "depth features were standardised, trained with a ReLU on the FC output, which "
                "DepthEncoder no longer has, so its features would not be the ones that run's "
                "actor was trained on. Pre-train a new encoder (uav-fusion-train without "
                "--encoder, or encoder_pretrain.pretrain_encoder), or load with strict=False to "
                "keep feature_mean = 0 / feature_std = 1 (raw linear features; "
                "encoder_pretrain.fit_feature_stats can then standardise them)."
            )
            if strict:
                raise RuntimeError(msg)
            warnings.warn(msg, stacklevel=2)
        return super().load_state_dict(state_dict, strict=strict)


@functools.lru_cache(maxsize=4)
def bin_offsets(n: int) -> tuple[torch.Tensor, torch.Tensor]:
    """``(cos, sin)`` of the angle from bin ``i`` to bin ``j`` of ``n`` uniform bins, ``[n, n]``
    indexed ``[j, i]`` (ray ``j``, return ``i``): the fixed table :func:`free_travel` reads
    (computed once per ``n``; shared, never modified)."""
    idx = torch.arange(n, dtype=torch.float32)
    delta = (2.0 * math.pi / n) * (idx[:, None] - idx[None, :])  # [j, i]: ray j from return i
    return torch.cos(delta), torch.sin(delta)


def free_travel(
    lidar: torch.Tensor, clearance: float, cos_delta: torch.Tensor, sin_delta: torch.Tensor
) -> torch.Tensor:
    """``[B, N]`` normalised ranges (bins uniform over 360 deg) -> ``[B, N]``: how far a disc of
    radius ``clearance`` flies along each bin's centre ray before it touches a return, each bin's
    return placed at its centre angle; capped at 1 (the maximum range, also "no return").
    ``cos_delta``, ``sin_delta``: :func:`bin_offsets` of N.

    Written for the deployed batch of one (a decision's LiDAR branch, the graph the C++ actor
    runs): the ``[B, ray, return]`` layout makes the minimum over the returns a contiguous
    reduction, and the misses are one mask filled in place. The values are exactly those of the
    direct form (``hit = across2 < c2 & along + half > 0 & r < 0.999``, ``travel = where(hit,
    max(along - half, 0), 1)``): the same products, square root and minimum (order-free).
    """
    r = lidar[:, None, :]  # [B, 1, return]
    along = r * cos_delta  # return i's distance along ray j
    s = r * sin_delta
    across2 = s * s  # its squared distance from ray j
    c2 = clearance * clearance
    half = torch.sqrt(torch.clamp_min(c2 - across2, 0.0))
    # missed: beyond the disc's reach of the ray, behind it, or no return (the maximum range)
    miss = (across2 >= c2) | (along + half <= 0.0) | (r >= 0.999)
    travel = torch.clamp_min(along - half, 0.0).masked_fill_(miss, 1.0)
    return torch.clamp_max(travel.amin(dim=2), 1.0)


def lidar_free_travel(
    lidar: torch.Tensor,
    clearance: float,
    frames: int,
    cos_delta: torch.Tensor,
    sin_delta: torch.Tensor,
) -> torch.Tensor:
    """:func:`free_travel` of each of ``frames`` scans: ``[B, K * N]`` (K scans of N bins,
    oldest first) -> ``[B, K * N]``, computed on ``[B * K, N]`` (frames = 1: :func:`free_travel`
    itself)."""
    b = lidar.shape[0]
    n = cos_delta.shape[0]
    free = free_travel(lidar.reshape(b * frames, n), clearance, cos_delta, sin_delta)
    return free.reshape(b, frames * n)


class LidarEncoder(nn.Module):
    """FC 128 -> 128 + ReLU over the down-sampled LiDAR ranges (the paper's).

    Two fixed (not learned) input channels of ours, off by default, are part of the network
    (exported with it), so the C++ observation is unchanged:

    - ``proximity > 0`` adds ``min(1, proximity / max(r, 1e-3))`` of the normalised range ``r``
      per bin. With ranges normalised by 10 m, the linear bins put a collision (1 m) at 0.10 and a
      safe pass (1.2 m) at 0.12: the decisions that matter differ by 2 % of the input range.
      ``proximity = 0.1`` maps 1 m to 1.0, 1.2 m to 0.83 and 10 m to 0.1.
    - ``clearance > 0`` adds the *free travel* per bin: how far a disc of radius ``clearance``
      (normalised like the ranges; 0.1 = the 1 m collision distance) flies along the bin's centre
      ray before it touches any bin's return (placed at that bin's centre angle). A thin pole is
      a one-bin dip in the ranges but closes every ray that passes within the clearance of it
      (asin(1 / 3) = 19.5 deg either side at 3 m), and a gap narrower than twice the clearance
      closes; with ``proximity`` the free travel gets its proximity channel too. The returns are
      a min per bin, so this is exact up to the bin width (2.8 deg).

    **LiDAR history** (``frames`` K > 1; ``observation.lidar_frames`` of the sim config): the
    input is ``[B, K * in_dim]``, the K latest scans oldest first. The per-bin channels above are
    computed per scan (``[B, K * N] -> [B * K, N]``), then one linear layer reads all of them
    (frame-major: scan 0's channels, then scan 1's, ...), so the network can compare scans (motion,
    closing speed). ``frames = 1`` is the module above exactly: same parameters, same state
    dict, same outputs.
    """

    def __init__(
        self,
        in_dim: int = LIDAR_DIM,
        out_dim: int = FEATURE_DIM,
        proximity: float = 0.0,
        clearance: float = 0.0,
        frames: int = 1,
    ) -> None:
        """One linear layer ``frames x in_dim x channels -> out_dim`` (``in_dim``: bins of a
        scan)."""
        super().__init__()
        for name, v in (("proximity", proximity), ("clearance", clearance)):
            if not (math.isfinite(v) and v >= 0.0):
                raise ValueError(f"lidar {name} must be finite and >= 0, got {v!r}")
        if not (isinstance(frames, int) and 1 <= frames <= 16):
            raise ValueError(f"lidar frames must be an int in [1, 16], got {frames!r}")
        self.proximity = float(proximity)
        self.clearance = float(clearance)
        self.in_dim = int(in_dim)
        self.frames = int(frames)
        cos_delta, sin_delta = bin_offsets(in_dim)
        self.register_buffer("cos_delta", cos_delta, persistent=False)  # not in the state dict
        self.register_buffer("sin_delta", sin_delta, persistent=False)
        per_range = 2 if proximity > 0 else 1
        self.fc = nn.Linear(frames * in_dim * per_range * (2 if clearance > 0 else 1), out_dim)

    def forward(
        self,
        lidar: torch.Tensor,
        free: Optional[torch.Tensor] = None,  # noqa: UP007 (TorchScript reads no X | None)
    ) -> torch.Tensor:
        """``[B, K * 128]`` -> ``[B, 128]``; ``free``: :func:`lidar_free_travel` of ``lidar`` if
        already computed (the trainer caches it in the replay buffer), else computed here."""
        b = lidar.shape[0]
        x = lidar.reshape(b * self.frames, self.in_dim)  # one row per scan
        channels = [x]
        if self.clearance > 0:
            if free is None:
                f = free_travel(x, self.clearance, self.cos_delta, self.sin_delta)
            else:
                f = free.reshape(b * self.frames, self.in_dim)
            channels.append(f)
        if self.proximity > 0:
            p = self.proximity
            channels += [torch.clamp(p / torch.clamp(c, min=1e-3), max=1.0) for c in channels]
        h = torch.cat(channels, dim=1)  # [B * K, N * channels]
        return F.relu(self.fc(h.reshape(b, self.frames * h.shape[1])))


class StateEncoder(nn.Module):
    """FC 5 -> 128 + ReLU over ``[d, sin(theta_diff), cos(theta_diff), v, w]``."""

    def __init__(self, in_dim: int = STATE_DIM, out_dim: int = FEATURE_DIM) -> None:
        """One linear layer ``in_dim -> out_dim``."""
        super().__init__()
        self.fc = nn.Linear(in_dim, out_dim)

    def forward(self, state: torch.Tensor) -> torch.Tensor:
        """``[B, 5]`` -> ``[B, 128]``."""
        return F.relu(self.fc(state))


class FusionEncoder(nn.Module):
    """Per-sensor encoders concatenated in the order ``[lidar, depth, state]``.

    ``sensors``: ``"fusion"`` (all three, 384 features), ``"depth"`` (depth + state, 256),
    ``"lidar"`` (lidar + state, 256) or ``"state"`` (the state alone, 128: a standard task's
    observation vector). ``depth_features=True``: the depth input is already the
    128-d output of a pre-trained, frozen :class:`DepthEncoder` (read from key
    ``"depth_features"``, e.g. cached in the replay buffer) and the depth branch is the identity.
    ``lidar_frames``: scans in the ``"lidar"`` input (:class:`LidarEncoder`'s ``frames``).
    """

    def __init__(
        self,
        sensors: str = "fusion",
        depth_features: bool = False,
        lidar_dim: int = LIDAR_DIM,
        state_dim: int = STATE_DIM,
        depth_shape: tuple[int, int, int] = DEPTH_SHAPE,
        feature_dim: int = FEATURE_DIM,
        lidar_proximity: float = 0.0,
        lidar_clearance: float = 0.0,
        lidar_frames: int = 1,
    ) -> None:
        """Build the branches that ``sensors`` selects (``lidar_proximity``, ``lidar_clearance``,
        ``lidar_frames``: see :class:`LidarEncoder`)."""
        super().__init__()
        if sensors not in SENSORS:
            raise ValueError(f"sensors must be one of {SENSORS}, got {sensors!r}")
        self.sensors = sensors
        self.depth_features = bool(depth_features)
        self.depth_key = "depth_features" if depth_features else "depth"
        self.lidar: LidarEncoder | None = (
            LidarEncoder(lidar_dim, feature_dim, lidar_proximity, lidar_clearance, lidar_frames)
            if sensors in ("fusion", "lidar")
            else None
        )
        self.depth: nn.Module | None = None
        if sensors in ("fusion", "depth"):
            self.depth = nn.Identity() if depth_features else DepthEncoder(depth_shape, feature_dim)
        self.state = StateEncoder(state_dim, feature_dim)
        n_branches = 1 + int(self.lidar is not None) + int(self.depth is not None)
        self.out_dim = n_branches * feature_dim
        self.input_keys = [
            k
            for k, used in (
                ("lidar", self.lidar is not None),
                (self.depth_key, self.depth is not None),
                ("state", True),
            )
            if used
        ]

    def forward(self, obs: dict[str, torch.Tensor]) -> torch.Tensor:
        """Observation dict -> ``[B, out_dim]`` fused features."""
        feats: list[torch.Tensor] = []
        if self.lidar is not None:
            feats.append(self.lidar(obs["lidar"], obs.get("lidar_free")))
        if self.depth is not None:
            feats.append(self.depth(obs[self.depth_key]))
        feats.append(self.state(obs["state"]))
        return torch.cat(feats, dim=1)


def squash_action(u: torch.Tensor, gain: float, forward_only: bool = False) -> torch.Tensor:
    """Environment action ``clamp(gain * tanh(u), -1, 1)`` of a pre-tanh value ``u``.

    ``gain = 1`` returns ``tanh(u)`` itself: the autograd graph of plain tanh, so gain-1 training
    is bit-identical to the paper's SAC-P by construction, not by the luck of autograd's
    summation order (multiplying by 1.0 and clamping a tanh output change no value).
    ``forward_only``: the speed (column 0) is then mapped affinely onto [0, 1], ``(a + 1) / 2``:
    the policy never flies backwards, where its depth camera does not look.
    """
    a = torch.tanh(u) if gain == 1.0 else torch.clamp(gain * torch.tanh(u), -1.0, 1.0)
    if forward_only:
        a = torch.cat([0.5 * (a[..., :1] + 1.0), a[..., 1:]], dim=-1)
    return a


def tanh_gaussian_log_prob(
    u: torch.Tensor, mean: torch.Tensor, log_std: torch.Tensor
) -> torch.Tensor:
    """Log-density of ``a = tanh(u)``, ``u ~ N(mean, exp(log_std))``, summed over the last axis.

    ``log pi(a) = log N(u; mean, std) - sum log(1 - tanh(u)^2)``, with the correction in the
    overflow-free form ``log(1 - tanh(u)^2) = 2 * (log 2 - u - softplus(-2u))``.
    """
    # literals, not module globals: TorchScript cannot close over a Python float
    z = (u - mean) * torch.exp(-log_std)
    gauss = -0.5 * z * z - log_std - 0.9189385332046727  # 0.5 * log(2 pi)
    correction = 2.0 * (0.6931471805599453 - u - F.softplus(-2.0 * u))  # log 2
    return (gauss - correction).sum(dim=-1)


class Actor(nn.Module):
    """SAC's squashed-Gaussian policy: encoder -> MLP 2 x 256 -> mean and log-std heads.

    ``log_std`` is clamped to ``[LOG_STD_MIN, LOG_STD_MAX] = [-20, 2]``; ``u = mean + std * xi``,
    ``xi ~ N(0, I)`` (reparameterised). Log-probs have shape ``[B]``.

    **Action gain** ``g = action_gain >= 1`` (dimensionless; 1 = the paper's SAC-P exactly): the
    environment action is ``a = clamp(g tanh(u), -1, 1)`` (sampled, mean and deterministic
    actions alike) and the log-prob is that of ``x = g tanh(u)`` *before* the clamp,
    ``log pi(x) = tanh_gaussian_log_prob(u) - A log g`` (A = action dimensions). Why: with plain
    tanh the entropy bonus charges ``alpha * -log(1 - a^2)`` per dimension and step for flying
    at ``|a|`` near 1 (3.9 nats at 0.99, unbounded towards 1), which caps SAC's deterministic
    speed near 0.9 v_max. With ``g > 1``, ``|a| = 1`` is reached at ``|tanh u| = 1/g`` at a
    finite cost (``g = 1.2``: ``-log(1 - 1/g^2) - log g = 1.0`` nats of the log-density's
    squashing term), and the clamp makes the region beyond +-1 free of entropy cost: every
    ``x`` in ``[1, g)`` is executed as 1 (likewise -1) at a moderate density, while the log-prob
    ignores the point mass the clamp puts at +-1 (it scores samples with the smooth density of
    ``x``), so flying at full speed no longer means squeezing ``u`` towards the tanh asymptote.
    The critic only sees executed, clamped actions (replay buffer and actor update alike), so
    Q is never evaluated beyond [-1, 1]; the clamp's zero gradient there leaves the entropy term
    alone to pull ``u`` back.

    **Forward only** (``forward_only``; False = the paper's symmetric speed range): the speed is
    ``(a_v + 1) / 2`` in [0, 1] (see :func:`squash_action`), its log-density ``log 2`` higher
    than that of ``a_v`` (the map halves the range). Why: stalled episodes flew backwards in a
    quarter of their decisions against 3 % in successful ones (validation/baffles, the shipped
    model), and backwards the depth camera sees nothing of where the UAV goes.
    """

    def __init__(
        self,
        sensors: str = "fusion",
        depth_features: bool = False,
        action_dim: int = ACTION_DIM,
        hidden: tuple[int, ...] = (256, 256),
        action_gain: float = 1.0,
        lidar_proximity: float = 0.0,
        lidar_clearance: float = 0.0,
        forward_only: bool = False,
        lidar_frames: int = 1,
        state_dim: int = STATE_DIM,
    ) -> None:
        """Build the encoder (see :class:`FusionEncoder`) and the policy MLP.

        ``action_gain``: the gain ``g >= 1`` of the class docstring (1.0: plain tanh).
        ``lidar_proximity``, ``lidar_clearance``, ``lidar_frames``: see :class:`LidarEncoder`
        (0, 0, 1: the paper's). ``state_dim``: the sim config's ``state_size`` (5, or 5 + 2 per
        ``observation.track_lags`` entry).
        ``forward_only``: speeds in [0, 1] (class docstring; False: [-1, 1], the paper's).
        """
        super().__init__()
        if not (math.isfinite(action_gain) and action_gain >= 1.0):
            raise ValueError(f"action_gain must be finite and >= 1, got {action_gain!r}")
        self.encoder = FusionEncoder(
            sensors,
            depth_features,
            lidar_proximity=lidar_proximity,
            lidar_clearance=lidar_clearance,
            lidar_frames=lidar_frames,
            state_dim=state_dim,
        )
        self.trunk = mlp(self.encoder.out_dim, hidden)
        self.mean_head = nn.Linear(hidden[-1], action_dim)
        self.log_std_head = nn.Linear(hidden[-1], action_dim)
        self.action_dim = action_dim
        self.log_std_min = LOG_STD_MIN
        self.log_std_max = LOG_STD_MAX
        self.action_gain = float(action_gain)
        self.forward_only = bool(forward_only)
        #: log-density shift of x = g tanh(u): -A log g (exactly 0.0 for g = 1), + log 2 for the
        #: forward-only speed's halved range
        self.log_prob_shift = -action_dim * math.log(self.action_gain) + (
            math.log(2.0) if self.forward_only else 0.0
        )

    @torch.jit.export
    def dist_params(self, obs: dict[str, torch.Tensor]) -> tuple[torch.Tensor, torch.Tensor]:
        """``(mean, log_std)`` of the pre-tanh Gaussian, log_std clamped to [-20, 2]."""
        h = self.trunk(self.encoder(obs))
        log_std = torch.clamp(self.log_std_head(h), self.log_std_min, self.log_std_max)
        return self.mean_head(h), log_std

    def forward(
        self, obs: dict[str, torch.Tensor]
    ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """Sample: ``(action [B, A], log_prob [B], mean_action [B, A])``.

        ``action = clamp(g tanh(u), -1, 1)``, ``log_prob`` = log-density of ``g tanh(u)``
        (before the clamp), ``mean_action = clamp(g tanh(mean), -1, 1)``.
        """
        mean, log_std = self.dist_params(obs)
        u = mean + torch.exp(log_std) * torch.randn_like(mean)
        # action first, then the log-prob, as before the gain existed: the other order changes
        # the order in which autograd sums u's gradients (last bits of an update; tested)
        action = squash_action(u, self.action_gain, self.forward_only)
        log_prob = tanh_gaussian_log_prob(u, mean, log_std)
        if self.log_prob_shift != 0.0:
            log_prob = log_prob + self.log_prob_shift
        return action, log_prob, squash_action(mean, self.action_gain, self.forward_only)

    @torch.jit.export
    def deterministic(self, obs: dict[str, torch.Tensor]) -> torch.Tensor:
        """The evaluation action ``clamp(g tanh(mean), -1, 1)`` (speed mapped when forward only)."""
        return squash_action(
            self.mean_head(self.trunk(self.encoder(obs))), self.action_gain, self.forward_only
        )

    def policy_head(self) -> nn.Sequential:
        """Fused features -> pre-tanh mean (shares this actor's parameters; no gain, no clamp)."""
        return nn.Sequential(self.trunk, self.mean_head)


def orthogonal_init(module: nn.Module, gain: float) -> None:
    """Orthogonal weights of ``gain`` and zero biases for every linear and convolutional layer
    in ``module`` (Stable-Baselines3's on-policy initialisation, ``ActorCriticPolicy``)."""
    for m in module.modules():
        if isinstance(m, nn.Linear | nn.Conv2d):
            nn.init.orthogonal_(m.weight, gain=gain)
            if m.bias is not None:
                nn.init.zeros_(m.bias)


class PPOActor(Actor):
    """PPO's policy: :class:`Actor`'s encoder, MLP and tanh squash (so the deterministic and the
    exported action are the same as every other method's) with Stable-Baselines3's on-policy
    choices: a **state-independent** log-std, one learned parameter per action dimension
    initialised at 0 (SD 1), and orthogonal initialisation, gain sqrt(2) for the encoder and the
    MLP, 0.01 for the mean head (initial means near 0: the first rollouts explore around
    ``tanh(0)``). A state-dependent, unregularised log-std head (SAC's, no entropy bonus under
    PPO) let the SD grow to its clamp, e^2 = 7.4, where tanh turns the policy into a bang-bang
    coin flip."""

    def __init__(
        self,
        sensors: str = "fusion",
        depth_features: bool = False,
        action_dim: int = ACTION_DIM,
        hidden: tuple[int, ...] = (256, 256),
        state_dim: int = STATE_DIM,
        lidar_proximity: float = 0.0,
        lidar_clearance: float = 0.0,
    ) -> None:
        """Build the encoder and MLP (see :class:`Actor`), the log-std vector and the init."""
        super().__init__(
            sensors,
            depth_features,
            action_dim,
            hidden,
            lidar_proximity=lidar_proximity,
            lidar_clearance=lidar_clearance,
            state_dim=state_dim,
        )
        del self.log_std_head
        self.log_std = nn.Parameter(torch.zeros(action_dim))
        orthogonal_init(self.encoder, math.sqrt(2.0))
        orthogonal_init(self.trunk, math.sqrt(2.0))
        orthogonal_init(self.mean_head, 0.01)

    @torch.jit.export
    def dist_params(self, obs: dict[str, torch.Tensor]) -> tuple[torch.Tensor, torch.Tensor]:
        """``(mean, log_std)``: the log-std is the same for every state (clamped to [-20, 2])."""
        mean = self.mean_head(self.trunk(self.encoder(obs)))
        log_std = torch.clamp(self.log_std, self.log_std_min, self.log_std_max)
        return mean, log_std.expand_as(mean)


class DeterministicActor(nn.Module):
    """TD3 / DDPG policy: encoder -> MLP 2 x 256 -> tanh, actions in [-1, 1]."""

    def __init__(
        self,
        sensors: str = "fusion",
        depth_features: bool = False,
        action_dim: int = ACTION_DIM,
        hidden: tuple[int, ...] = (256, 256),
        state_dim: int = STATE_DIM,
        lidar_proximity: float = 0.0,
        lidar_clearance: float = 0.0,
    ) -> None:
        """Build the encoder (see :class:`FusionEncoder`; ``lidar_proximity``,
        ``lidar_clearance``: :class:`LidarEncoder`'s extra channels) and the policy MLP."""
        super().__init__()
        self.encoder = FusionEncoder(
            sensors,
            depth_features,
            state_dim=state_dim,
            lidar_proximity=lidar_proximity,
            lidar_clearance=lidar_clearance,
        )
        self.trunk = mlp(self.encoder.out_dim, hidden)
        self.out = nn.Linear(hidden[-1], action_dim)
        self.action_dim = action_dim

    def preactivation(self, obs: dict[str, torch.Tensor]) -> torch.Tensor:
        """``[B, A]`` action before its tanh (TD3's optional penalty reads it)."""
        return self.out(self.trunk(self.encoder(obs)))

    def forward(self, obs: dict[str, torch.Tensor]) -> torch.Tensor:
        """``[B, A]`` action in [-1, 1]."""
        return torch.tanh(self.preactivation(obs))

    @torch.jit.export
    def deterministic(self, obs: dict[str, torch.Tensor]) -> torch.Tensor:
        """Same as :meth:`forward` (for an interface shared with :class:`Actor`)."""
        return self.forward(obs)

    def policy_head(self) -> nn.Sequential:
        """Fused features -> pre-tanh action (shares this actor's parameters)."""
        return nn.Sequential(self.trunk, self.out)


class Critic(nn.Module):
    """Twin Q functions: one encoder, two MLP 2 x 256 heads on ``[features, action]``."""

    def __init__(
        self,
        sensors: str = "fusion",
        depth_features: bool = False,
        action_dim: int = ACTION_DIM,
        hidden: tuple[int, ...] = (256, 256),
        lidar_proximity: float = 0.0,
        lidar_clearance: float = 0.0,
        lidar_frames: int = 1,
        state_dim: int = STATE_DIM,
    ) -> None:
        """Build the encoder (see :class:`FusionEncoder`) and the two Q heads (``state_dim``: see
        :class:`Actor`)."""
        super().__init__()
        self.encoder = FusionEncoder(
            sensors,
            depth_features,
            lidar_proximity=lidar_proximity,
            lidar_clearance=lidar_clearance,
            lidar_frames=lidar_frames,
            state_dim=state_dim,
        )
        in_dim = self.encoder.out_dim + action_dim
        self.q1_head = mlp(in_dim, hidden, 1)
        self.q2_head = mlp(in_dim, hidden, 1)

    def forward(
        self, obs: dict[str, torch.Tensor], action: torch.Tensor
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """``(q1 [B], q2 [B])``; the encoder runs once for both heads."""
        x = torch.cat([self.encoder(obs), action], dim=1)
        return self.q1_head(x).squeeze(-1), self.q2_head(x).squeeze(-1)

    @torch.jit.export
    def q1(self, obs: dict[str, torch.Tensor], action: torch.Tensor) -> torch.Tensor:
        """``q1 [B]`` only (TD3's actor loss)."""
        return self.q1_head(torch.cat([self.encoder(obs), action], dim=1)).squeeze(-1)


class ValueFunction(nn.Module):
    """PPO's state value ``V(s)``: its own encoder -> MLP 2 x 256 -> 1."""

    def __init__(
        self,
        sensors: str = "fusion",
        depth_features: bool = False,
        hidden: tuple[int, ...] = (256, 256),
        state_dim: int = STATE_DIM,
        lidar_proximity: float = 0.0,
        lidar_clearance: float = 0.0,
    ) -> None:
        """Build the encoder (see :class:`FusionEncoder` and :class:`DeterministicActor`) and
        the value MLP."""
        super().__init__()
        self.encoder = FusionEncoder(
            sensors,
            depth_features,
            state_dim=state_dim,
            lidar_proximity=lidar_proximity,
            lidar_clearance=lidar_clearance,
        )
        self.head = mlp(self.encoder.out_dim, hidden, 1)

    def forward(self, obs: dict[str, torch.Tensor]) -> torch.Tensor:
        """``V [B]``."""
        return self.head(self.encoder(obs)).squeeze(-1)


class ExportableActor(nn.Module):
    """Deployment policy: plain tensors in, deterministic action in [-1, 1] out.

    The output is ``clamp(g tanh(head), -1, 1)`` with the actor's ``action_gain`` g (1 for a
    :class:`DeterministicActor` or a gain-1 :class:`Actor`: plain tanh), its speed mapped onto
    [0, 1] for a ``forward_only`` actor, i.e. exactly ``actor.deterministic``; gain and mapping
    are constants of the frozen TorchScript graph.

    ``forward(lidar [B, K * 128], depth, state [B, 5]) -> [B, 2]`` (K: the actor's LiDAR
    frames, 1 by default). ``depth`` is the stack
    ``[B, 4, 64, 64]`` when ``depth_input == "depth"``, or ``[B, 128]`` depth features when
    ``depth_input == "depth_features"``. Exporting an end-to-end actor with
    ``depth_input="depth_features"`` drops its CNN: pair it with
    ``ExportableDepthEncoder(actor.encoder.depth)`` (the depth_encoder nodelet's model) so the
    features come from the actor's own CNN. A branch the actor's ``sensors`` lacks ignores its
    argument (the signature stays the same for every model). The module holds deep copies, so
    further training does not change an export.

    ``forward`` is :meth:`lidar_features` then :meth:`act_on_lidar_features`, both exported
    (:data:`EXPORTED_METHODS`): the C++ decision runs the LiDAR branch when the scan comes, while
    the depth CNN is still at work, and the rest when the features come.
    """

    def __init__(self, actor: nn.Module, depth_input: str = "depth") -> None:
        """Wrap an :class:`Actor` or :class:`DeterministicActor`."""
        super().__init__()
        if depth_input not in ("depth", "depth_features"):
            raise ValueError(f"depth_input must be depth or depth_features, got {depth_input!r}")
        enc = actor.encoder
        if depth_input == "depth" and enc.depth_features and enc.depth is not None:
            raise ValueError("actor reads depth features: export with depth_input='depth_features'")
        self.sensors: str = enc.sensors
        self.depth_input: str = depth_input
        self.lidar = copy.deepcopy(enc.lidar)
        self.depth: nn.Module | None = None
        if enc.depth is not None:
            self.depth = copy.deepcopy(enc.depth) if depth_input == "depth" else nn.Identity()
        self.state = copy.deepcopy(enc.state)
        self.head = copy.deepcopy(actor.policy_head())
        self.action_gain: float = float(getattr(actor, "action_gain", 1.0))
        self.forward_only: bool = bool(getattr(actor, "forward_only", False))

    def forward(
        self, lidar: torch.Tensor, depth: torch.Tensor, state: torch.Tensor
    ) -> torch.Tensor:
        """Deterministic action ``[B, 2]`` in [-1, 1]."""
        return self.act_on_lidar_features(self.lidar_features(lidar), depth, state)

    @torch.jit.export
    def lidar_features(self, lidar: torch.Tensor) -> torch.Tensor:
        """The LiDAR branch alone: ``[B, K * 128]`` -> ``[B, 128]`` (``[B, 0]`` for an actor
        without one). The C++ decision runs it when the scan comes, ahead of the depth features
        (``act_on_lidar_features`` then finishes the decision): the split of ``forward``, with
        the same operations, so the same numbers."""
        if self.lidar is None:
            return torch.zeros(lidar.shape[0], 0)
        return self.lidar(lidar)

    @torch.jit.export
    def act_on_lidar_features(
        self, lidar_features: torch.Tensor, depth: torch.Tensor, state: torch.Tensor
    ) -> torch.Tensor:
        """``forward`` with its LiDAR branch's output given (:meth:`lidar_features`)."""
        feats: list[torch.Tensor] = []
        if self.lidar is not None:
            feats.append(lidar_features)
        if self.depth is not None:
            feats.append(self.depth(depth))
        feats.append(self.state(state))
        return squash_action(
            self.head(torch.cat(feats, dim=1)), self.action_gain, self.forward_only
        )


class CompactDepthEncoder(nn.Module):
    """A cheaper stand-in for a trained :class:`DepthEncoder`, distilled to compute its features.

    The paper's CNN costs 13.5 M multiply-adds per stack (its second convolution and residual
    block 11.4 M of them) and is most of a decision's critical path in the ROS pipeline
    (docs/nodelets.md). This network keeps its first two convolutions' geometry with fewer
    channels and drops the residual block::

        input                    4 x 64 x 64
        conv (4,3)/2 pad (2,1)  c1 x 33 x 32   + ReLU
        conv (4,3)/2 pad (2,1)  c2 x 17 x 16   + ReLU
        avg pool 2x2            c2 x  8 x  8
        flatten -> FC (linear)  128

    It has no pre-training of its own: :mod:`.distill` fits it to reproduce a teacher
    encoder's standardised features (what the teacher's actor was trained on), so its output is
    already in the teacher's units and it needs no ``feature_mean``/``feature_std``.
    """

    def __init__(
        self,
        channels: tuple[int, int] = (16, 16),
        in_shape: tuple[int, int, int] = DEPTH_SHAPE,
        out_dim: int = FEATURE_DIM,
    ):
        """Build the CNN with ``channels`` = (c1, c2) for inputs of ``in_shape`` (C, H, W)."""
        super().__init__()
        c1, c2 = (int(c) for c in channels)
        if c1 < 1 or c2 < 1:
            raise ValueError(f"CompactDepthEncoder channels must be positive, got {channels}")
        self.conv1 = nn.Conv2d(in_shape[0], c1, kernel_size=(4, 3), stride=2, padding=(2, 1))
        self.conv2 = nn.Conv2d(c1, c2, kernel_size=(4, 3), stride=2, padding=(2, 1))
        self.pool = nn.AvgPool2d(2)
        with torch.no_grad():
            n_flat = self._conv_features(torch.zeros(1, *in_shape)).shape[1]
        self.fc = nn.Linear(n_flat, out_dim)
        self.channels = (c1, c2)
        self.in_shape = tuple(in_shape)
        self.out_dim = int(out_dim)

    def _conv_features(self, depth: torch.Tensor) -> torch.Tensor:
        x = F.relu(self.conv1(depth))
        x = F.relu(self.conv2(x))
        return torch.flatten(self.pool(x), 1)

    def forward(self, depth: torch.Tensor) -> torch.Tensor:
        """``[B, 4, 64, 64]`` -> ``[B, 128]``, in the teacher's standardised feature units."""
        return self.fc(self._conv_features(depth))


def conv_macs(module: nn.Module, in_shape: tuple[int, ...] = DEPTH_SHAPE) -> int:
    """Multiply-adds of one forward pass of ``module`` (its Conv2d and Linear layers) at batch 1."""
    total = 0

    def hook(layer: nn.Module, _inp: tuple[torch.Tensor, ...], out: torch.Tensor) -> None:
        nonlocal total
        if isinstance(layer, nn.Conv2d):
            k = layer.in_channels // layer.groups * layer.kernel_size[0] * layer.kernel_size[1]
            total += out.numel() * k
        elif isinstance(layer, nn.Linear):
            total += layer.in_features * layer.out_features

    handles = [
        m.register_forward_hook(hook)
        for m in module.modules()
        if isinstance(m, nn.Conv2d | nn.Linear)
    ]
    try:
        with torch.no_grad():
            module(torch.zeros(1, *in_shape))
    finally:
        for h in handles:
            h.remove()
    return total


class ExportableDepthEncoder(nn.Module):
    """Deployment CNN: depth stack ``[B, 4, 64, 64]`` -> ``[B, 128]`` features (a deep copy).

    The features are the encoder's standardised ones: ``feature_mean``/``feature_std`` are
    copied with it and become constants of the frozen TorchScript graph.
    """

    def __init__(self, encoder: nn.Module) -> None:
        """Wrap a :class:`DepthEncoder` (e.g. ``actor.encoder.depth``) or a distilled
        :class:`CompactDepthEncoder`."""
        super().__init__()
        if not isinstance(encoder, DepthEncoder | CompactDepthEncoder):
            raise TypeError(
                f"expected a DepthEncoder or CompactDepthEncoder, got {type(encoder).__name__}"
            )
        self.encoder = copy.deepcopy(encoder)

    def forward(self, depth: torch.Tensor) -> torch.Tensor:
        """``[B, 4, 64, 64]`` -> ``[B, 128]``."""
        return self.encoder(depth)


#: Methods of an exported module besides ``forward`` that freezing keeps and the C++ core may
#: call (core::Policy): :class:`ExportableActor`'s split of its forward pass.
EXPORTED_METHODS = ("lidar_features", "act_on_lidar_features")


def to_torchscript(
    module: nn.Module, freeze: bool = True, optimize: bool = False
) -> torch.jit.ScriptModule:
    """``torch.jit.script`` a copy of ``module`` in eval mode; optionally freeze and optimise.

    Save the frozen module (``freeze=True``), not the optimised one: ``optimize=True``
    (``torch.jit.optimize_for_inference``) folds the convolutions into MKLDNN constants, and
    torch 1.13 saves those into a file that ``torch.jit.load`` then rejects ("required keyword
    attribute 'value' is undefined"). Apply the optimisation after loading instead
    (``torch::jit::optimize_for_inference`` in LibTorch, or in Python on the loaded module).
    """
    m = copy.deepcopy(module).eval()
    scripted = torch.jit.script(m)
    # exported methods besides forward survive freezing (ExportableActor's split of forward)
    methods = [n for n in EXPORTED_METHODS if hasattr(scripted, n)]
    if optimize:
        frozen = torch.jit.freeze(scripted, preserved_attrs=methods)
        return torch.jit.optimize_for_inference(frozen, other_methods=methods)
    if freeze:
        return torch.jit.freeze(scripted, preserved_attrs=methods)
    return scripted
