"""n-step returns for the off-policy learners (``sac.n_step``; 1 = the paper's one-step target).

Each env's last ``n`` steps wait in a ring; once ``n`` are there, the oldest leaves as one replay
transition ``(s_t, a_t, R, s_{t+k}, done, k)`` with ``R = sum_{j<k} gamma^j r_{t+j}`` and
``k = n``, and the critic's target becomes ``R + gamma^k (1 - done) V(s_{t+k})``
(:meth:`uav_fusion_nav_trainer.sac_p.SACP.update`). When an episode ends, every step still
waiting leaves at once with its shorter ``k``, bootstrapping from the episode's final observation
(``done`` = terminated, so a time-limit truncation still bootstraps, as the one-step buffer does).

Like most n-step SAC implementations (and Rainbow, D4PG for their learners), the intermediate
steps' entropy bonuses are left out of ``R`` and the return is not corrected for being collected
by an older policy: with n = 3 and a replay of 500k that bias is small, and what n buys is that
the reward of a detour reaches the decision that started it n times faster.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

__all__ = ["NStepAccumulator"]

#: ``add(obs, action, reward, next_obs, done, nsteps)`` of the replay buffer
AddFn = Callable[..., Any]


class NStepAccumulator:
    """Turns the vectorised env's one-step transitions into n-step ones (see the module doc)."""

    def __init__(self, n: int, gamma: float, num_envs: int) -> None:
        """``n`` >= 1 steps, discount ``gamma`` in (0, 1], ``num_envs`` envs stepping together."""
        if int(n) < 1:
            raise ValueError(f"sac.n_step must be >= 1, got {n}")
        if not 0.0 < gamma <= 1.0:
            raise ValueError(f"gamma must be in (0, 1], got {gamma}")
        self.n, self.gamma, self.num_envs = int(n), float(gamma), int(num_envs)
        # [n, N, ...] rings (slot = t % n), allocated at the first step from its shapes
        self._obs: dict[str, np.ndarray] | None = None
        self._action: np.ndarray | None = None
        self._reward = np.zeros((self.n, self.num_envs), np.float64)
        self._count = np.zeros(self.num_envs, np.int64)  # steps waiting per env (<= n)
        self._t = 0  # steps seen (the ring slot of the next one is t % n)

    def push(
        self,
        obs: Mapping[str, np.ndarray],
        action: np.ndarray,
        reward: np.ndarray,
        next_obs: Mapping[str, np.ndarray],
        terminated: np.ndarray,
        truncated: np.ndarray,
        add: AddFn,
    ) -> int:
        """Takes one step of every env and hands the finished n-step transitions to ``add``.

        ``next_obs`` holds each env's observation after this step (its final one where the
        episode ended). Returns how many transitions were added.
        """
        action = np.asarray(action, np.float32)
        reward = np.asarray(reward, np.float64).reshape(self.num_envs)
        terminated = np.asarray(terminated, bool).reshape(self.num_envs)
        ended = terminated | np.asarray(truncated, bool).reshape(self.num_envs)
        if self._obs is None:
            self._obs = {
                k: np.zeros((self.n, *np.shape(v)), np.asarray(v).dtype) for k, v in obs.items()
            }
            self._action = np.zeros((self.n, *action.shape), np.float32)
        slot = self._t % self.n
        for k, v in obs.items():
            self._obs[k][slot] = v
        self._action[slot] = action
        self._reward[slot] = reward
        self._count += 1
        self._t += 1
        added = 0
        # Envs with n steps waiting and still flying: the oldest leaves with k = n. Every env
        # writes the same slot each step, so the oldest is slot t % n for all of them.
        full = (self._count == self.n) & ~ended
        if full.any():
            order = (self._t + np.arange(self.n)) % self.n  # oldest first
            ret = (self.gamma ** np.arange(self.n))[:, None] * self._reward[order][:, full]
            add(
                {k: v[order[0]][full] for k, v in self._obs.items()},
                self._action[order[0]][full],
                ret.sum(0).astype(np.float32),
                {k: np.asarray(v)[full] for k, v in next_obs.items()},
                np.zeros(int(full.sum()), bool),
                np.full(int(full.sum()), self.n, np.int64),
            )
            added += int(full.sum())
            self._count[full] -= 1
        # Envs whose episode ended: everything waiting leaves, the oldest with the longest k.
        for i in np.flatnonzero(ended):
            c = int(self._count[i])
            slots = (self._t - c + np.arange(c)) % self.n  # oldest first
            r = self._reward[slots, i]
            ks = c - np.arange(c)  # steps from each waiting step to the final observation
            rets = np.array([np.dot(self.gamma ** np.arange(k), r[c - k :]) for k in ks])
            add(
                {k: v[slots, i] for k, v in self._obs.items()},
                self._action[slots, i],
                rets.astype(np.float32),
                {k: np.repeat(np.asarray(v)[i : i + 1], c, axis=0) for k, v in next_obs.items()},
                np.full(c, terminated[i]),
                ks.astype(np.int64),
            )
            added += c
            self._count[i] = 0
        return added

    def state_dict(self) -> dict[str, Any]:
        """The steps waiting (so a resumed run loses none)."""
        return dict(self.__dict__)

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Inverse of :meth:`state_dict`."""
        self.__dict__.update(state)
