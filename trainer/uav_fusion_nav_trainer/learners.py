"""The learners the training loop drives, one interface for every algorithm:
``act(fobs, step, rng)`` -> actions, ``observe(...)`` the step's transitions, ``learn(step, rng)``
-> (updates done, last metrics), and ``state_dict`` / ``load_state_dict`` for checkpoints.

- :class:`OffPolicyLearner`: SAC-P, SAC, TD3, DDPG through one replay buffer (prioritized for
  SAC-P, uniform otherwise), n-step transitions where configured, updates-per-step;
- :class:`OnPolicyLearner`: PPO through on-policy rollouts;
- :class:`OracleWarmup`: demonstrations of the feasibility oracle (warm-up, ``demo_envs``);
- :func:`build_learner`: agent, replay buffer or rollout, and learner from the algorithm and
  its configs (the one place that knows which algorithm needs what).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
import torch

from .envs import UavFusionNavVecEnv
from .networks import ACTION_DIM, MEMORY_ALGOS, STATE_DIM, require_memory_support
from .nstep import NStepAccumulator
from .per import FieldSpec, PrioritizedReplayBuffer, default_obs_spec, linear_schedule
from .ppo import PPO, RolloutBuffer
from .sac_p import SACP
from .td3 import TD3

if TYPE_CHECKING:
    from .train import TrainConfig

__all__ = [
    "OffPolicyLearner",
    "OnPolicyLearner",
    "OracleWarmup",
    "as_tensors",
    "build_learner",
    "check_warmup",
    "make_warmup",
    "replay_spec",
    "uses_oracle_warmup",
]


def as_tensors(obs: dict[str, np.ndarray]) -> dict[str, torch.Tensor]:
    """Numpy observation dict -> torch tensors (no copy where the arrays are contiguous)."""
    return {k: torch.from_numpy(np.ascontiguousarray(v)) for k, v in obs.items()}


class OracleWarmup:
    """Demonstrations from the feasibility oracle (``uav_fusion_nav_sim.Oracle``): it plans each
    env's episode on the true layout and tracks the path; Gaussian noise widens the demonstrated
    states and actions. The transitions are ordinary replay entries (off-policy data): the whole
    batch during the warm-up (``warmup_policy: oracle``), the first ``demo_envs`` envs after it."""

    def __init__(self, env: UavFusionNavVecEnv, noise: float, v_min: float = -1.0) -> None:
        """One oracle per env of the batch, planned on the episodes now in flight; speeds are
        clipped to ``[v_min, 1]`` (0 for a forward-only actor: demonstrations in its range)."""
        import uav_fusion_nav_sim as sim

        self.env, self.noise, self.v_min = env, noise, v_min
        self.oracles = [sim.Oracle(env.sim_config) for _ in range(env.num_envs)]
        self.replan(np.ones(env.num_envs, bool))

    def replan(self, which: np.ndarray) -> None:
        """Plans the new episodes of the envs flagged in ``which`` (after their autoreset)."""
        for i in np.flatnonzero(which):
            self.oracles[i].reset(self.env.batch.env(int(i)))

    def act(self, rng: np.random.Generator, n: int | None = None) -> np.ndarray:
        """Noisy oracle actions in [-1, 1] for the first ``n`` envs (all: None), ``[n, 2]``."""
        oracles = self.oracles[: self.env.num_envs if n is None else n]
        a = np.array([o.act(self.env.batch.env(i)) for i, o in enumerate(oracles)], np.float32)
        a += self.noise * rng.standard_normal(a.shape).astype(np.float32)
        a[:, 0] = np.clip(a[:, 0], self.v_min, 1.0)
        return np.clip(a, -1.0, 1.0)


class OffPolicyLearner:
    """SAC-P, SAC, TD3, DDPG: replay buffer (prioritized or uniform) and updates-per-step."""

    def __init__(
        self, agent: SACP | TD3, buffer: PrioritizedReplayBuffer, tcfg: TrainConfig, beta0: float
    ) -> None:
        """``beta0``: initial PER exponent (annealed to 1; irrelevant for a uniform buffer)."""
        self.agent, self.buffer, self.tcfg, self.beta0 = agent, buffer, tcfg, beta0
        self.n_updates_due = 0.0
        n_step = getattr(agent.cfg, "n_step", 1)  # SAC-P / SAC only (TD3's target is one-step)
        self.nstep = (
            NStepAccumulator(n_step, agent.cfg.gamma, tcfg.num_envs) if n_step > 1 else None
        )

    def act(self, fobs: dict[str, np.ndarray], step: int, rng: np.random.Generator) -> np.ndarray:
        """Uniform random warm-up actions, then the agent's exploration policy."""
        if step < self.tcfg.learning_starts:
            shape = (self.tcfg.num_envs, self.agent.actor.action_dim)
            actions = rng.uniform(-1, 1, shape).astype(np.float32)
            if self.tcfg.warmup_forward or getattr(self.agent.cfg, "forward_only", False):
                actions[:, 0] = np.abs(actions[:, 0])
            return actions
        return self.agent.act(as_tensors(fobs))

    def observe(self, fobs, actions, reward, fnext, ffinal, terminated, truncated) -> None:
        """Store the transitions (bootstrapping through truncations: ``done`` = terminated);
        with ``n_step`` > 1 as n-step transitions, once their n steps (or episode end) are in."""
        if self.nstep is None:
            self.buffer.add(fobs, actions, reward, ffinal, terminated)
        else:
            self.nstep.push(fobs, actions, reward, ffinal, terminated, truncated, self.buffer.add)

    def learn(self, step: int, rng: np.random.Generator) -> tuple[int, dict[str, float]]:
        """The updates due at ``step``; returns (count, last metrics)."""
        if step < self.tcfg.learning_starts:
            return 0, {}
        self.n_updates_due += self.tcfg.updates_per_step * self.tcfg.num_envs
        beta = linear_schedule(self.beta0, 1.0, self.tcfg.total_steps, step)
        n, metrics = 0, {}
        while self.n_updates_due >= 1.0:
            batch, idx, weights = self.buffer.sample(self.agent.cfg.batch_size, beta)
            td, metrics = self.agent.update(batch, weights)
            self.buffer.update_priorities(idx, td)
            self.n_updates_due -= 1.0
            n += 1
        return n, metrics

    def state_dict(self) -> dict[str, Any]:
        """Agent, buffer, the fractional update counter and the n-step transitions waiting."""
        return {
            "agent": self.agent.state_dict(),
            "buffer": dict(self.buffer.__dict__),
            "n_updates_due": self.n_updates_due,
            "nstep": None if self.nstep is None else self.nstep.state_dict(),
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Inverse of :meth:`state_dict`."""
        self.agent.load_state_dict(state["agent"])
        self.buffer.__dict__.update(state["buffer"])
        self.n_updates_due = state["n_updates_due"]
        if self.nstep is not None and state.get("nstep"):
            self.nstep.load_state_dict(state["nstep"])


class OnPolicyLearner:
    """PPO: a rollout of ``n_steps`` per env, then the update."""

    def __init__(
        self,
        agent: PPO,
        obs_shapes: dict[str, tuple[int, ...]],
        num_envs: int,
        action_dim: int = ACTION_DIM,
    ) -> None:
        """Preallocate the rollout."""
        self.agent = agent
        self.rollout = RolloutBuffer(agent.cfg.n_steps, num_envs, obs_shapes, action_dim)
        self._pending: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        self._last_next: dict[str, np.ndarray] | None = None

    def act(self, fobs: dict[str, np.ndarray], step: int, rng: np.random.Generator) -> np.ndarray:
        """A sample of the current policy (its ``u``, log-prob and value kept for the rollout)."""
        action, u, logp, value = self.agent.explore(as_tensors(fobs))
        self._pending = (u, logp, value)
        return action

    def observe(self, fobs, actions, reward, fnext, ffinal, terminated, truncated) -> None:
        """Add the step; a truncated episode's reward gets ``gamma V(s_final)``."""
        assert self._pending is not None, "observe() without act()"
        cfg = self.agent.cfg
        r = np.asarray(reward, np.float32) * cfg.reward_scale
        cut = np.asarray(truncated, bool) & ~np.asarray(terminated, bool)
        if cut.any():
            final = {k: v[cut] for k, v in ffinal.items()}
            r[cut] += cfg.gamma * self.agent.values(as_tensors(final))
        u, logp, value = self._pending
        done = np.asarray(terminated, bool) | np.asarray(truncated, bool)
        self.rollout.add(fobs, u, logp, value, r, np.zeros_like(r), done)
        self._last_next = fnext
        self._pending = None

    def learn(self, step: int, rng: np.random.Generator) -> tuple[int, dict[str, float]]:
        """The PPO update once the rollout is full (next values: the following step's)."""
        ro = self.rollout
        if not ro.full:
            return 0, {}
        ro.next_values[:-1] = ro.values[1:]
        ro.next_values[-1] = self.agent.values(as_tensors(self._last_next))
        before = self.agent.updates
        metrics = self.agent.update(ro, rng)
        return self.agent.updates - before, metrics

    def state_dict(self) -> dict[str, Any]:
        """The agent (a rollout in progress is not saved; it restarts on resume)."""
        return {"agent": self.agent.state_dict()}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Inverse of :meth:`state_dict`."""
        self.agent.load_state_dict(state["agent"])
        self.rollout.t = 0


def replay_spec(
    sensors: str,
    depth_features: bool,
    lidar_free: bool,
    lidar_size: int = 128,
    state_size: int = STATE_DIM,
) -> dict[str, FieldSpec]:
    """The observation fields a learner stores: the frozen CNN's ``depth_features`` where the
    run has an encoder, ``lidar`` (``lidar_size``: the sim config's ``lidar_size``, frames x
    bins) unless depth-only, the cached ``lidar_free`` with a LiDAR clearance
    (:class:`~uav_fusion_nav_trainer.train.FeatureObs` says which), and ``state``
    (``state_size``: the sim config's, 5 + 2 per track lag)."""
    spec = {
        k: v
        for k, v in default_obs_spec(
            depth_features=True, lidar_dim=lidar_size, state_dim=state_size
        ).items()
        if k != "depth_features" or depth_features
    }
    if sensors == "depth":
        spec.pop("lidar")
    elif lidar_free:
        spec["lidar_free"] = spec["lidar"]
    return spec


def build_learner(
    algo: str,
    agent_cfg: Any,
    tcfg: TrainConfig,
    sensors: str,
    spec: dict[str, FieldSpec],
    seed: int,
    lidar_frames: int = 1,
    action_dim: int = ACTION_DIM,
) -> tuple[SACP | TD3 | PPO, OffPolicyLearner | OnPolicyLearner]:
    """The agent of ``algo`` (on depth features) and its learner: PPO's rollout of ``spec``'s
    shapes, or the replay buffer of ``spec`` (prioritized for SAC-P, uniform for SAC, TD3, DDPG).
    ``lidar_frames`` (the sim config's ``observation.lidar_frames``) and a state longer than the
    paper's 5 (``spec["state"]``: ``observation.track_lags``): SAC-P and SAC only. ``sensors``
    ``"state"`` with a ``spec`` of the state alone and another ``action_dim``: a standard task
    (:mod:`.reference`)."""
    state_dim = spec["state"].shape[0]
    if sensors != "state":
        require_memory_support(algo, lidar_frames, state_dim)
    if algo == "ppo":
        agent = PPO(agent_cfg, sensors, True, action_dim, state_dim)
        shapes = {k: v.shape for k, v in spec.items()}
        return agent, OnPolicyLearner(agent, shapes, tcfg.num_envs, action_dim)
    if algo in MEMORY_ALGOS:
        agent = SACP(agent_cfg, sensors, True, lidar_frames, state_dim, action_dim)
        prioritized = agent_cfg.prioritized
    else:
        agent = TD3(agent_cfg, sensors, True, action_dim, state_dim)
        prioritized = False
    buffer = PrioritizedReplayBuffer(
        agent_cfg.buffer_size,
        spec,
        action_dim=action_dim,
        lam=agent_cfg.per_lambda if prioritized else 0.0,
        eps=agent_cfg.per_eps if prioritized else 1e-6,
        seed=seed,
    )
    beta0 = agent_cfg.per_beta0 if prioritized else 1.0
    return agent, OffPolicyLearner(agent, buffer, tcfg, beta0)


def check_warmup(tcfg: TrainConfig, algo: str) -> None:
    """Refuses a warm-up setting the loop cannot run (ValueError naming the field)."""
    if tcfg.warmup_policy not in ("uniform", "oracle"):
        raise ValueError(f"train.warmup_policy {tcfg.warmup_policy!r} is not uniform or oracle")
    if not 0 <= tcfg.demo_envs < tcfg.num_envs or (tcfg.demo_envs and algo == "ppo"):
        raise ValueError(
            f"train.demo_envs {tcfg.demo_envs} must be in [0, num_envs) and 0 for ppo (on-policy)"
        )


def make_warmup(
    env: UavFusionNavVecEnv, tcfg: TrainConfig, algo: str, agent_cfg: Any, step: int
) -> OracleWarmup | None:
    """The oracle where the run still needs it at ``step``: the oracle warm-up not yet over, or
    ``demo_envs`` (None otherwise)."""
    if (uses_oracle_warmup(tcfg, algo) and step < tcfg.learning_starts) or tcfg.demo_envs:
        v_min = 0.0 if getattr(agent_cfg, "forward_only", False) else -1.0
        return OracleWarmup(env, tcfg.warmup_noise, v_min)
    return None


def uses_oracle_warmup(tcfg: TrainConfig, algo: str) -> bool:
    """Whether the warm-up steps are the oracle's (off-policy learners only)."""
    return tcfg.warmup_policy == "oracle" and algo != "ppo"
