"""PPO (Schulman et al. 2017), the paper's on-policy baseline, on the same networks and envs.

Clipped surrogate objective with generalised advantage estimation (GAE, Schulman et al. 2016):

- rollouts of ``n_steps`` decisions from each of the N vectorised envs; the policy is a
  squashed Gaussian with a state-independent log-std and orthogonal initialisation
  (:class:`~uav_fusion_nav_trainer.networks.PPOActor`: Stable-Baselines3's on-policy choices;
  the tanh keeps export and the deterministic evaluation action ``tanh(mean)`` the same as for
  every other method), the pre-tanh sample ``u`` is stored so the log-probabilities are exact;
  the value function is orthogonally initialised too (gain sqrt(2), 1 on its output);
- a timeout (truncation) bootstraps: its reward gets ``+ gamma V(s_final)``; a termination does
  not;
- ``epochs`` passes of shuffled minibatches: loss ``-min(rho A, clip(rho, 1-eps, 1+eps) A) +
  vf_coef (V - R)^2 - ent_coef H``, advantages normalised per minibatch, entropy estimated as
  ``-log pi`` of the stored samples, gradient norm clipped; the update stops (before that
  minibatch's step, for the rest of its epochs) as soon as one minibatch's approximate KL
  exceeds ``1.5 target_kl`` (if set), as SB3's PPO does.

Written by hand for the same reason as TD3 (docs/training.md): one env, feature cache, evaluation
and export path for every method.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
import torch

from .networks import (
    ACTION_DIM,
    STATE_DIM,
    PPOActor,
    ValueFunction,
    orthogonal_init,
    tanh_gaussian_log_prob,
)

__all__ = ["PPO", "PPOConfig", "RolloutBuffer", "gae"]


@dataclass
class PPOConfig:
    """Hyper-parameters (trainer/configs/ppo.yaml holds the shipped values)."""

    gamma: float = 0.99
    gae_lambda: float = 0.95
    lr: float = 3e-4
    n_steps: int = 256  #: decisions per env per rollout (x num_envs transitions)
    epochs: int = 10
    minibatch_size: int = 64
    clip_range: float = 0.2
    vf_coef: float = 0.5
    ent_coef: float = 0.0
    max_grad_norm: float = 0.5
    #: stop the update at the first minibatch whose approximate KL exceeds 1.5 x this
    target_kl: float | None = None
    reward_scale: float = 0.05
    hidden: tuple[int, ...] = field(default_factory=lambda: (256, 256))
    #: the LiDAR branch's extra channels, as SAC-P's (sac_p.SACPConfig; 0: the paper's branch)
    lidar_proximity: float = 0.0
    lidar_clearance: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        """Plain dict (for logs and the model manifest)."""
        d = asdict(self)
        d["hidden"] = list(self.hidden)
        return d


def gae(
    rewards: np.ndarray,
    values: np.ndarray,
    next_values: np.ndarray,
    dones: np.ndarray,
    gamma: float,
    lam: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Advantages and returns ``[T, N]`` by GAE.

    ``values[t]`` is ``V(s_t)``, ``next_values[t]`` is ``V(s_{t+1})`` (ignored where
    ``dones[t]``: the episode ended, a truncation's bootstrap already being in the reward).
    """
    t_len = rewards.shape[0]
    adv = np.zeros_like(rewards, dtype=np.float64)
    last = np.zeros(rewards.shape[1:], dtype=np.float64)
    for t in reversed(range(t_len)):
        nonterminal = 1.0 - dones[t].astype(np.float64)
        delta = rewards[t] + gamma * nonterminal * next_values[t] - values[t]
        last = delta + gamma * lam * nonterminal * last
        adv[t] = last
    return adv.astype(np.float32), (adv + values).astype(np.float32)


class RolloutBuffer:
    """One rollout of ``n_steps`` x ``num_envs`` transitions (agent-side observations)."""

    def __init__(
        self,
        n_steps: int,
        num_envs: int,
        obs_shapes: dict[str, tuple[int, ...]],
        action_dim: int = ACTION_DIM,
    ):
        """Preallocate the arrays."""
        self.n_steps, self.num_envs = n_steps, num_envs
        self.obs = {k: np.zeros((n_steps, num_envs, *s), np.float32) for k, s in obs_shapes.items()}
        self.u = np.zeros((n_steps, num_envs, action_dim), np.float32)
        self.logp = np.zeros((n_steps, num_envs), np.float32)
        self.values = np.zeros((n_steps, num_envs), np.float32)
        self.next_values = np.zeros((n_steps, num_envs), np.float32)
        self.rewards = np.zeros((n_steps, num_envs), np.float32)
        self.dones = np.zeros((n_steps, num_envs), np.bool_)
        self.t = 0

    @property
    def full(self) -> bool:
        """True once ``n_steps`` steps are stored."""
        return self.t >= self.n_steps

    def add(
        self,
        obs: dict[str, np.ndarray],
        u: np.ndarray,
        logp: np.ndarray,
        value: np.ndarray,
        reward: np.ndarray,
        next_value: np.ndarray,
        done: np.ndarray,
    ) -> None:
        """One vectorised step; ``reward`` is scaled and includes any truncation bootstrap."""
        t = self.t
        for k in self.obs:
            self.obs[k][t] = obs[k]
        self.u[t], self.logp[t], self.values[t] = u, logp, value
        self.rewards[t], self.next_values[t], self.dones[t] = reward, next_value, done
        self.t += 1


class PPO:
    """Actor, value function, optimiser and the PPO update (see the module docstring)."""

    def __init__(
        self,
        cfg: PPOConfig,
        sensors: str = "fusion",
        depth_features: bool = True,
        action_dim: int = ACTION_DIM,
        state_dim: int = STATE_DIM,
    ) -> None:
        """Build the policy and the value function (separate encoders, one Adam)."""
        self.cfg = cfg
        hidden = tuple(cfg.hidden)
        lidar = {"lidar_proximity": cfg.lidar_proximity, "lidar_clearance": cfg.lidar_clearance}
        self.actor = PPOActor(sensors, depth_features, action_dim, hidden, state_dim, **lidar)
        self.value = ValueFunction(sensors, depth_features, hidden, state_dim, **lidar)
        orthogonal_init(self.value, math.sqrt(2.0))
        orthogonal_init(self.value.head[-1], 1.0)
        self.params = [*self.actor.parameters(), *self.value.parameters()]
        self.opt = torch.optim.Adam(self.params, lr=cfg.lr)
        self.updates = 0

    alpha = float("nan")  #: no temperature

    @torch.no_grad()
    def act(self, obs: dict[str, torch.Tensor], deterministic: bool = False) -> np.ndarray:
        """Actions in [-1, 1] (``tanh(mean)`` when ``deterministic``)."""
        if deterministic:
            return self.actor.deterministic(obs).numpy()
        return self.actor(obs)[0].numpy()

    @torch.no_grad()
    def explore(
        self, obs: dict[str, torch.Tensor]
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(action, u, log_prob, V(s))`` of a sample from the current policy."""
        mean, log_std = self.actor.dist_params(obs)
        u = mean + torch.exp(log_std) * torch.randn_like(mean)
        logp = tanh_gaussian_log_prob(u, mean, log_std)
        return torch.tanh(u).numpy(), u.numpy(), logp.numpy(), self.value(obs).numpy()

    @torch.no_grad()
    def values(self, obs: dict[str, torch.Tensor]) -> np.ndarray:
        """``V(s)`` as numpy."""
        return self.value(obs).numpy()

    def update(self, rollout: RolloutBuffer, rng: np.random.Generator) -> dict[str, float]:
        """``epochs`` passes over the rollout; returns the last minibatch's metrics."""
        cfg = self.cfg
        adv, ret = gae(
            rollout.rewards,
            rollout.values,
            rollout.next_values,
            rollout.dones,
            cfg.gamma,
            cfg.gae_lambda,
        )
        n = rollout.n_steps * rollout.num_envs
        flat = {k: torch.from_numpy(v.reshape(n, *v.shape[2:])) for k, v in rollout.obs.items()}
        u = torch.from_numpy(rollout.u.reshape(n, rollout.u.shape[-1]))
        logp_old = torch.from_numpy(rollout.logp.reshape(n))
        adv_t, ret_t = torch.from_numpy(adv.reshape(n)), torch.from_numpy(ret.reshape(n))
        metrics: dict[str, float] = {}
        mb = min(cfg.minibatch_size, n)
        kl_limit = None if cfg.target_kl is None else 1.5 * cfg.target_kl
        for _ in range(cfg.epochs):
            perm = torch.from_numpy(rng.permutation(n))
            for start in range(0, n - mb + 1, mb):
                idx = perm[start : start + mb]
                obs = {k: v[idx] for k, v in flat.items()}
                mean, log_std = self.actor.dist_params(obs)
                logp = tanh_gaussian_log_prob(u[idx], mean, log_std)
                log_ratio = logp - logp_old[idx]
                ratio = log_ratio.exp()
                with torch.no_grad():
                    kl = float(((ratio - 1) - log_ratio).mean())  # k3 estimator
                if kl_limit is not None and kl > kl_limit:
                    rollout.t = 0
                    return {**metrics, "approx_kl": kl}
                a = adv_t[idx]
                a = (a - a.mean()) / (a.std() + 1e-8)
                pg_loss = -torch.min(
                    ratio * a, ratio.clamp(1 - cfg.clip_range, 1 + cfg.clip_range) * a
                ).mean()
                v_loss = (self.value(obs) - ret_t[idx]).pow(2).mean()
                entropy = -logp.mean()
                loss = pg_loss + cfg.vf_coef * v_loss - cfg.ent_coef * entropy
                self.opt.zero_grad(set_to_none=True)
                loss.backward()
                torch.nn.utils.clip_grad_norm_(self.params, cfg.max_grad_norm)
                self.opt.step()
                self.updates += 1
                metrics = {
                    "loss/actor": float(pg_loss),
                    "loss/critic": float(v_loss),
                    "entropy": float(entropy),
                    "approx_kl": kl,
                    "clip_fraction": float(((ratio - 1).abs() > cfg.clip_range).float().mean()),
                }
        rollout.t = 0
        return metrics

    def state_dict(self) -> dict[str, Any]:
        """Everything a resumed run needs."""
        return {
            "actor": self.actor.state_dict(),
            "value": self.value.state_dict(),
            "opt": self.opt.state_dict(),
            "updates": self.updates,
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Inverse of :meth:`state_dict`."""
        self.actor.load_state_dict(state["actor"])
        self.value.load_state_dict(state["value"])
        self.opt.load_state_dict(state["opt"])
        self.updates = int(state["updates"])
