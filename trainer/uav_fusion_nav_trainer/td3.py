"""TD3 (Fujimoto et al. 2018) and DDPG (Lillicrap et al. 2016), the paper's deterministic
baselines, on the same networks, replay buffer (uniform) and training loop as SAC-P.

One class, two configurations (trainer/configs/td3.yaml, ddpg.yaml):

- TD3: twin critics with the clipped double-Q target
  ``y = r + gamma (1 - done) min_j Q'_j(s', clip(mu'(s') + clip(N(0, sigma'), -c, c), -1, 1))``,
  the actor and the targets updated every ``policy_delay`` critic updates.
- DDPG: ``twin=False, policy_delay=1, target_noise=0``: one critic (the Critic module's first
  head), ``y = r + gamma (1 - done) Q'_1(s', mu'(s'))``, actor and targets every update.

Both explore with Gaussian action noise of SD ``explore_noise`` (clipped to [-1, 1]); actor and
critic targets move by EMA rate ``tau``. Written by hand rather than taken from Stable-Baselines3
so that every method shares the frozen-feature replay buffer, the vectorised C++ envs, the
evaluation and the export (see docs/training.md).
"""

from __future__ import annotations

import copy
import math
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
import torch

from .networks import ACTION_DIM, STATE_DIM, Critic, DeterministicActor, soft_update

__all__ = ["TD3", "TD3Config"]


@dataclass
class TD3Config:
    """Hyper-parameters (trainer/configs/td3.yaml and ddpg.yaml hold the shipped values)."""

    gamma: float = 0.99
    tau: float = 0.005
    actor_lr: float = 3e-4
    critic_lr: float = 3e-4
    batch_size: int = 128
    buffer_size: int = 200_000
    reward_scale: float = 0.05
    hidden: tuple[int, ...] = field(default_factory=lambda: (256, 256))
    grad_clip: float = 10.0
    twin: bool = True  #: clipped double-Q (TD3); False: one critic (DDPG)
    policy_delay: int = 2  #: critic updates per actor/target update
    target_noise: float = 0.2  #: SD of the target policy smoothing noise (0: none)
    target_noise_clip: float = 0.5
    explore_noise: float = 0.1  #: SD of the Gaussian exploration noise on [-1, 1] actions
    #: weight of the mean squared pre-tanh action in the actor's loss (0: SB3's TD3 and DDPG); it
    #: pulls a saturated actor back where tanh's gradient has vanished (docs/training.md)
    preactivation_penalty: float = 0.0
    #: the LiDAR branch's extra channels, as SAC-P's (sac_p.SACPConfig; 0: the paper's branch),
    #: so that a baseline can read the same inputs as SAC-P
    lidar_proximity: float = 0.0
    lidar_clearance: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        """Plain dict (for logs and the model manifest)."""
        d = asdict(self)
        d["hidden"] = list(self.hidden)
        return d


class TD3:
    """Networks, optimisers and the update of TD3 / DDPG (see the module docstring)."""

    def __init__(
        self,
        cfg: TD3Config,
        sensors: str = "fusion",
        depth_features: bool = True,
        action_dim: int = ACTION_DIM,
        state_dim: int = STATE_DIM,
    ) -> None:
        """Build actor, critic and their targets (``action_dim``, ``state_dim``: the UAV's by
        default, or a standard task's, :mod:`.reference`)."""
        if cfg.policy_delay < 1:
            raise ValueError(f"policy_delay must be >= 1, got {cfg.policy_delay}")
        if not (math.isfinite(cfg.preactivation_penalty) and cfg.preactivation_penalty >= 0):
            raise ValueError(
                f"preactivation_penalty must be finite and >= 0, got {cfg.preactivation_penalty}"
            )
        self.cfg = cfg
        hidden = tuple(cfg.hidden)
        lidar = {"lidar_proximity": cfg.lidar_proximity, "lidar_clearance": cfg.lidar_clearance}
        self.actor = DeterministicActor(
            sensors, depth_features, action_dim, hidden, state_dim, **lidar
        )
        self.critic = Critic(
            sensors, depth_features, action_dim, hidden, state_dim=state_dim, **lidar
        )
        self.actor_target = copy.deepcopy(self.actor).requires_grad_(False)
        self.critic_target = copy.deepcopy(self.critic).requires_grad_(False)
        self.actor_opt = torch.optim.Adam(self.actor.parameters(), lr=cfg.actor_lr)
        self.critic_opt = torch.optim.Adam(self.critic.parameters(), lr=cfg.critic_lr)
        self.updates = 0
        self._actor_loss = float("nan")

    alpha = float("nan")  #: no temperature (the training log's column stays empty)

    @torch.no_grad()
    def act(self, obs: dict[str, torch.Tensor], deterministic: bool = False) -> np.ndarray:
        """``mu(s)``, plus exploration noise unless ``deterministic`` (float32 ``[B, A]``)."""
        a = self.actor(obs)
        if not deterministic and self.cfg.explore_noise > 0:
            a = (a + self.cfg.explore_noise * torch.randn_like(a)).clamp(-1.0, 1.0)
        return a.numpy()

    def _q(self, critic: Critic, obs: dict[str, torch.Tensor], a: torch.Tensor) -> torch.Tensor:
        if self.cfg.twin:
            q1, q2 = critic(obs, a)
            return torch.min(q1, q2)
        return critic.q1(obs, a)

    def update(
        self, batch: dict[str, Any], weights: torch.Tensor
    ) -> tuple[np.ndarray, dict[str, float]]:
        """One critic step (and, every ``policy_delay``, an actor and target step).

        ``weights`` are importance weights (all ones with the uniform buffer); returns
        (|TD errors| ``[B]``, metrics).
        """
        cfg = self.cfg
        obs, next_obs = batch["obs"], batch["next_obs"]
        action, done = batch["action"], batch["done"]
        reward = batch["reward"] * cfg.reward_scale
        with torch.no_grad():
            next_a = self.actor_target(next_obs)
            if cfg.target_noise > 0:
                noise = (cfg.target_noise * torch.randn_like(next_a)).clamp(
                    -cfg.target_noise_clip, cfg.target_noise_clip
                )
                next_a = (next_a + noise).clamp(-1.0, 1.0)
            y = reward + cfg.gamma * (1.0 - done) * self._q(self.critic_target, next_obs, next_a)
        if cfg.twin:
            q1, q2 = self.critic(obs, action)
            td1, td2 = y - q1, y - q2
            critic_loss = 0.5 * (weights * (td1.pow(2) + td2.pow(2))).mean()
            td = 0.5 * (td1.abs() + td2.abs())
        else:
            q1 = self.critic.q1(obs, action)
            td1 = y - q1
            critic_loss = 0.5 * (weights * td1.pow(2)).mean()
            td = td1.abs()
        self.critic_opt.zero_grad(set_to_none=True)
        critic_loss.backward()
        if cfg.grad_clip > 0:
            torch.nn.utils.clip_grad_norm_(self.critic.parameters(), cfg.grad_clip)
        self.critic_opt.step()
        self.updates += 1

        if self.updates % cfg.policy_delay == 0:
            self.critic.requires_grad_(False)
            u = self.actor.preactivation(obs)
            actor_loss = -self.critic.q1(obs, torch.tanh(u)).mean()
            if cfg.preactivation_penalty > 0:
                actor_loss = actor_loss + cfg.preactivation_penalty * u.pow(2).mean()
            self.actor_opt.zero_grad(set_to_none=True)
            actor_loss.backward()
            if cfg.grad_clip > 0:
                torch.nn.utils.clip_grad_norm_(self.actor.parameters(), cfg.grad_clip)
            self.actor_opt.step()
            self.critic.requires_grad_(True)
            self._actor_loss = float(actor_loss)
            soft_update(self.critic, self.critic_target, cfg.tau)
            soft_update(self.actor, self.actor_target, cfg.tau)
        td_np = td.detach().numpy()
        return td_np, {
            "loss/critic": float(critic_loss),
            "loss/actor": self._actor_loss,
            "q/mean": float(q1.mean()),
            "td/mean_abs": float(td_np.mean()),
        }

    def state_dict(self) -> dict[str, Any]:
        """Everything a resumed run needs."""
        return {
            "actor": self.actor.state_dict(),
            "critic": self.critic.state_dict(),
            "actor_target": self.actor_target.state_dict(),
            "critic_target": self.critic_target.state_dict(),
            "actor_opt": self.actor_opt.state_dict(),
            "critic_opt": self.critic_opt.state_dict(),
            "updates": self.updates,
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Inverse of :meth:`state_dict`."""
        for name in ("actor", "critic", "actor_target", "critic_target"):
            getattr(self, name).load_state_dict(state[name])
        self.actor_opt.load_state_dict(state["actor_opt"])
        self.critic_opt.load_state_dict(state["critic_opt"])
        self.updates = int(state["updates"])
