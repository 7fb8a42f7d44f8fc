"""SAC-P: Soft Actor-Critic with proportional prioritized experience replay (paper section 3.2,
Algorithm 1). ``prioritized=False`` is plain SAC with uniform replay (the paper's SAC baseline),
through the same code path (``lam = 0`` in the buffer).

One update, as Algorithm 1 reads:

1. sample a mini-batch by priority, with importance-sampling weights ``w`` (beta annealed to 1);
2. soft target ``y = r + gamma (1 - done) (min_j Q'_j(s', a') - alpha log pi(a'|s'))``,
   ``a' ~ pi(.|s')``; with n-step returns (``n_step`` > 1, :mod:`.nstep`) ``r`` is the discounted
   sum of up to n rewards and ``gamma`` becomes ``gamma**k`` (k the steps to ``s'``);
3. critic loss ``mean(w * ((y - Q_1)^2 + (y - Q_2)^2)) / 2``;
4. actor loss ``mean(alpha log pi(a|s) - min_j Q_j(s, a))``, ``a ~ pi(.|s)`` (reparameterised);
5. temperature loss ``-mean(log_alpha * (log pi + H_target))`` (learned alpha);
6. EMA target update ``theta' <- tau theta + (1 - tau) theta'``;
7. new priorities ``|delta| + eps`` with ``delta`` the mean of the two critics' TD errors.

Action gain (``SACPConfig.action_gain`` = g, default 1 = the paper's SAC-P): the actor's
actions are ``clamp(g tanh(u), -1, 1)`` and ``log pi`` is the density of ``g tanh(u)`` before the
clamp (see :class:`~uav_fusion_nav_trainer.networks.Actor`). Every action a critic sees is a
clamped one: the replay buffer stores the actions the environment executed (``act`` returns
them clamped), and ``a'`` in step 2 and ``a`` in step 4 are the actor's clamped samples (a
``torch.clamp``, whose zero gradient beyond +-1 means Q is never extrapolated outside [-1, 1]).
"""

from __future__ import annotations

import copy
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
import torch

from .networks import ACTION_DIM, STATE_DIM, Actor, Critic, soft_update

__all__ = ["SACP", "SACPConfig"]


@dataclass
class SACPConfig:
    """Hyper-parameters (trainer/configs/sacp.yaml holds the shipped values)."""

    gamma: float = 0.99  #: discount
    tau: float = 0.005  #: EMA rate of the target critics
    actor_lr: float = 3e-4
    critic_lr: float = 3e-4
    alpha_lr: float = 3e-4
    init_alpha: float = 0.1  #: initial temperature
    target_entropy: float | None = None  #: None: -|A| (SAC's heuristic)
    batch_size: int = 128
    buffer_size: int = 200_000
    prioritized: bool = True  #: False: uniform replay (SAC baseline)
    per_lambda: float = 0.6  #: prioritisation exponent (paper's lambda)
    per_beta0: float = 0.4  #: initial IS exponent, annealed linearly to 1
    per_eps: float = 1e-6
    reward_scale: float = 0.05  #: rewards are O(100) at episode ends; SAC likes O(1)
    hidden: tuple[int, ...] = field(default_factory=lambda: (256, 256))
    grad_clip: float = 10.0  #: max gradient norm, 0 disables
    #: g >= 1 (dimensionless): actions clamp(g tanh(u), -1, 1), log-prob of g tanh(u); 1 = plain
    #: tanh (the paper). g > 1 lets the policy fly at |a| = 1 at a finite entropy cost.
    action_gain: float = 1.0
    #: True: the speed action is mapped onto [0, 1] (never backwards; networks.Actor); False:
    #: [-1, 1], the paper's
    forward_only: bool = False
    #: > 0: the LiDAR branch also reads a proximity channel min(1, p / range) of the normalised
    #: bins (networks.LidarEncoder; 0.1 = 1 m at the 10 m range); 0: the paper's branch
    lidar_proximity: float = 0.0
    #: > 0: the LiDAR branch also reads each bin's free travel for a disc of this radius
    #: (normalised like the bins; 0.1 = the 1 m collision distance; networks.LidarEncoder)
    lidar_clearance: float = 0.0
    #: >= 1 steps per replay transition (the critic's target bootstraps after n rewards;
    #: :mod:`.nstep`); 1 = the paper's one-step target
    n_step: int = 1

    def to_dict(self) -> dict[str, Any]:
        """Plain dict (for logs and the model manifest)."""
        d = asdict(self)
        d["hidden"] = list(self.hidden)
        return d


class SACP:
    """Networks, optimisers and the update of SAC-P (see the module docstring)."""

    def __init__(
        self,
        cfg: SACPConfig,
        sensors: str = "fusion",
        depth_features: bool = True,
        lidar_frames: int = 1,
        state_dim: int = STATE_DIM,
        action_dim: int = ACTION_DIM,
    ) -> None:
        """Build actor, twin critic, target critic and the learned temperature. ``lidar_frames``
        and ``state_dim``: scans in the LiDAR observation and floats of the state (the sim config's
        ``observation.lidar_frames`` and ``state_size``, not hyper-parameters of this section: the
        observation is the simulator's); ``action_dim``: the UAV's 2, or a standard task's
        (:mod:`.reference`)."""
        self.cfg = cfg
        self.sensors = sensors
        self.depth_features = depth_features
        self.lidar_frames = lidar_frames
        self.state_dim = state_dim
        hidden = tuple(cfg.hidden)
        self.actor = Actor(
            sensors,
            depth_features,
            action_dim,
            hidden,
            cfg.action_gain,
            cfg.lidar_proximity,
            cfg.lidar_clearance,
            cfg.forward_only,
            lidar_frames,
            state_dim,
        )
        self.critic = Critic(
            sensors,
            depth_features,
            action_dim,
            hidden,
            cfg.lidar_proximity,
            cfg.lidar_clearance,
            lidar_frames,
            state_dim,
        )
        self.critic_target = copy.deepcopy(self.critic).requires_grad_(False)
        self.log_alpha = torch.tensor(float(np.log(cfg.init_alpha)), requires_grad=True)
        self.target_entropy = (
            float(-action_dim) if cfg.target_entropy is None else float(cfg.target_entropy)
        )
        self.actor_opt = torch.optim.Adam(self.actor.parameters(), lr=cfg.actor_lr)
        self.critic_opt = torch.optim.Adam(self.critic.parameters(), lr=cfg.critic_lr)
        self.alpha_opt = torch.optim.Adam([self.log_alpha], lr=cfg.alpha_lr)
        self.updates = 0

    @property
    def alpha(self) -> float:
        """Current temperature."""
        return float(self.log_alpha.exp())

    @torch.no_grad()
    def act(self, obs: dict[str, torch.Tensor], deterministic: bool = False) -> np.ndarray:
        """Actions in [-1, 1] (clamped) for a batch of observations (float32 numpy ``[B, A]``)."""
        if deterministic:
            return self.actor.deterministic(obs).numpy()
        action, _, _ = self.actor(obs)
        return action.numpy()

    @torch.no_grad()
    def soft_target(
        self,
        next_obs: dict[str, torch.Tensor],
        reward: torch.Tensor,
        done: torch.Tensor,
        nsteps: torch.Tensor | None,
        alpha: torch.Tensor,
    ) -> torch.Tensor:
        """Step 2: ``r + gamma**k (1 - done) (min_j Q'_j(s', a') - alpha log pi(a'|s'))``,
        ``a' ~ pi(.|s')``, with ``k`` = ``nsteps`` (1 if None) and ``r`` already scaled."""
        # actor samples are clamp(g tanh(u), -1, 1): the critics only see actions in [-1, 1]
        next_action, next_logp, _ = self.actor(next_obs)
        q1_t, q2_t = self.critic_target(next_obs, next_action)
        discount = self.cfg.gamma if nsteps is None else self.cfg.gamma**nsteps
        return reward + discount * (1.0 - done) * (torch.min(q1_t, q2_t) - alpha * next_logp)

    def update(
        self, batch: dict[str, Any], weights: torch.Tensor
    ) -> tuple[np.ndarray, dict[str, float]]:
        """One gradient step of critics, actor and temperature; returns (|TD errors|, metrics)."""
        cfg = self.cfg
        obs, next_obs = batch["obs"], batch["next_obs"]
        action, done = batch["action"], batch["done"]
        reward = batch["reward"] * cfg.reward_scale
        alpha = self.log_alpha.exp().detach()

        y = self.soft_target(next_obs, reward, done, batch.get("nsteps"), alpha)
        q1, q2 = self.critic(obs, action)
        td1, td2 = y - q1, y - q2
        critic_loss = 0.5 * (weights * (td1.pow(2) + td2.pow(2))).mean()
        self.critic_opt.zero_grad(set_to_none=True)
        critic_loss.backward()
        if cfg.grad_clip > 0:
            torch.nn.utils.clip_grad_norm_(self.critic.parameters(), cfg.grad_clip)
        self.critic_opt.step()

        self.critic.requires_grad_(False)
        new_action, logp, _ = self.actor(obs)  # clamped; logp of g tanh(u) before the clamp
        q1_pi, q2_pi = self.critic(obs, new_action)
        actor_loss = (alpha * logp - torch.min(q1_pi, q2_pi)).mean()
        self.actor_opt.zero_grad(set_to_none=True)
        actor_loss.backward()
        if cfg.grad_clip > 0:
            torch.nn.utils.clip_grad_norm_(self.actor.parameters(), cfg.grad_clip)
        self.actor_opt.step()
        self.critic.requires_grad_(True)

        alpha_loss = -(self.log_alpha * (logp.detach() + self.target_entropy)).mean()
        self.alpha_opt.zero_grad(set_to_none=True)
        alpha_loss.backward()
        self.alpha_opt.step()

        soft_update(self.critic, self.critic_target, cfg.tau)
        self.updates += 1
        td = (0.5 * (td1.abs() + td2.abs())).detach().numpy()
        metrics = {
            "loss/critic": float(critic_loss),
            "loss/actor": float(actor_loss),
            "loss/alpha": float(alpha_loss),
            "alpha": float(alpha),
            "q/mean": float(q1.mean()),
            "entropy": float(-logp.mean()),
            "td/mean_abs": float(td.mean()),
        }
        return td, metrics

    def state_dict(self) -> dict[str, Any]:
        """Everything a resumed run needs (networks, targets, optimisers, temperature)."""
        return {
            "actor": self.actor.state_dict(),
            "critic": self.critic.state_dict(),
            "critic_target": self.critic_target.state_dict(),
            "log_alpha": self.log_alpha.detach().clone(),
            "actor_opt": self.actor_opt.state_dict(),
            "critic_opt": self.critic_opt.state_dict(),
            "alpha_opt": self.alpha_opt.state_dict(),
            "updates": self.updates,
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Inverse of :meth:`state_dict`."""
        self.actor.load_state_dict(state["actor"])
        self.critic.load_state_dict(state["critic"])
        self.critic_target.load_state_dict(state["critic_target"])
        with torch.no_grad():
            self.log_alpha.copy_(state["log_alpha"])
        self.actor_opt.load_state_dict(state["actor_opt"])
        self.critic_opt.load_state_dict(state["critic_opt"])
        self.alpha_opt.load_state_dict(state["alpha_opt"])
        self.updates = int(state["updates"])
