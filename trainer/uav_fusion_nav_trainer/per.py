"""Proportional prioritized experience replay (Schaul et al. 2016), as SAC-P uses it.

The paper's section 3.2.2 in code:

- priority of transition i: ``p_i = |delta_i| + eps``;
- sampling probability: ``P(i) = p_i**lam / sum_k p_k**lam`` (``lam`` is the paper's lambda,
  Schaul's alpha; ``lam = 0`` is uniform replay);
- importance-sampling weight: ``w_i = (N * P(i))**-beta``, normalised by the largest weight of
  the mini-batch; ``beta`` is annealed linearly to 1 (:func:`linear_schedule`);
- new transitions get the current maximum priority, so each is replayed at least once soon;
- priorities are refreshed after every update (:meth:`PrioritizedReplayBuffer.update_priorities`).

Sampling is stratified: the total priority mass is cut into ``batch_size`` equal segments and one
value is drawn uniformly in each, then the :class:`SumTree` maps each value to the leaf whose
prefix-sum interval holds it. Every operation is vectorised over the batch with numpy; loops run
over the depth of the tree (about 17 levels for 10**5 slots), never over samples.
"""

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch

__all__ = [
    "FieldSpec",
    "PrioritizedReplayBuffer",
    "SumTree",
    "default_obs_spec",
    "linear_schedule",
]


def linear_schedule(start: float, end: float, duration: int, t: int) -> float:
    """Value at step ``t`` of a linear ramp from ``start`` (t = 0) to ``end`` (t >= duration).

    Anneals the IS exponent ``beta`` to 1: ``linear_schedule(0.4, 1.0, total_steps, t)``.
    A ``duration`` of 0 or less returns ``end`` at once.
    """
    if duration <= 0:
        return float(end)
    frac = min(max(t / duration, 0.0), 1.0)
    return float(start + frac * (end - start))


class SumTree:
    """Array-backed binary sum tree over ``capacity`` non-negative priorities.

    Layout: ``2 * L`` float64 entries, ``L`` = the smallest power of two >= ``capacity``; node 1 is
    the root, node ``k`` has children ``2k`` and ``2k + 1``, leaf ``i`` is node ``L + i``. Leaves
    ``capacity .. L - 1`` stay 0. A parallel max tree of the same shape gives the current maximum
    priority in O(1). Both cost 32 bytes per leaf slot (up to 64 per slot when ``capacity`` is
    just over a power of two).

    Every internal node is recomputed as the sum of its two children (never updated by deltas),
    so a node is positive exactly when one of its children is, and float rounding cannot drift.
    """

    def __init__(self, capacity: int) -> None:
        """Create a tree of ``capacity`` leaves, all priorities 0."""
        if int(capacity) < 1:
            raise ValueError(f"SumTree capacity must be >= 1, got {capacity}")
        self._capacity = int(capacity)
        self._leaves = 1 << max(0, (self._capacity - 1).bit_length())
        self._depth = self._leaves.bit_length() - 1  # levels below the root
        self._sum = np.zeros(2 * self._leaves, dtype=np.float64)
        self._max = np.zeros(2 * self._leaves, dtype=np.float64)

    @property
    def capacity(self) -> int:
        """Number of leaves (priorities) the tree holds."""
        return self._capacity

    def total(self) -> float:
        """Sum of all priorities."""
        return float(self._sum[1])

    def max(self) -> float:
        """Largest priority currently stored (0 when all are 0)."""
        return float(self._max[1])

    def get(self, indices: np.ndarray | int) -> np.ndarray:
        """Priorities of the leaves ``indices``."""
        idx = self._check_indices(indices)
        return self._sum[self._leaves + idx].copy()

    def update(self, indices: np.ndarray | int, priorities: np.ndarray | float) -> None:
        """Set the priorities of leaves ``indices`` (batch; a repeated index keeps its last value).

        Raises ``ValueError`` for an index outside ``[0, capacity)`` or a priority that is
        negative, NaN or infinite.
        """
        idx = self._check_indices(indices)
        pri = np.broadcast_to(np.asarray(priorities, dtype=np.float64), idx.shape).ravel()
        if idx.size == 0:
            return
        if not np.all(np.isfinite(pri)) or np.any(pri < 0.0):
            raise ValueError("SumTree priorities must be finite and >= 0")
        # Keep the last occurrence of a repeated index (numpy leaves the order of duplicate
        # fancy-index writes unspecified).
        rev_unique, rev_pos = np.unique(idx[::-1], return_index=True)
        last_pri = pri[::-1][rev_pos]
        nodes = rev_unique + self._leaves
        self._sum[nodes] = last_pri
        self._max[nodes] = last_pri
        for _ in range(self._depth):
            nodes = np.unique(nodes >> 1)
            left = nodes << 1
            self._sum[nodes] = self._sum[left] + self._sum[left + 1]
            self._max[nodes] = np.maximum(self._max[left], self._max[left + 1])

    def find(self, values: np.ndarray | float) -> np.ndarray:
        """Leaf index whose prefix-sum interval ``[c_{i-1}, c_i)`` holds each value.

        ``c_i`` is the sum of priorities ``0..i``; this equals
        ``np.searchsorted(np.cumsum(priorities), values, side="right")`` for values in
        ``[0, total)``. Values are clipped to ``[0, total]``; a value at or above the total (or
        pushed there by rounding) maps to the last positive leaf. A zero-priority leaf is never
        returned. Raises ``ValueError`` when every priority is 0.
        """
        if not self._sum[1] > 0.0:
            raise ValueError("SumTree.find on a tree whose priorities are all 0")
        v = np.clip(np.asarray(values, dtype=np.float64).ravel(), 0.0, self._sum[1])
        node = np.ones(v.shape, dtype=np.int64)
        for _ in range(self._depth):
            left = node << 1
            left_sum = self._sum[left]
            right_sum = self._sum[left + 1]
            # Descend into a positive child only: right when the value lies past the left mass
            # (and the right has mass), or when the left child has no mass at all.
            go_right = ((v >= left_sum) & (right_sum > 0.0)) | (left_sum <= 0.0)
            v = np.where(go_right, v - left_sum, v)
            node = left + go_right
        return node - self._leaves

    def _check_indices(self, indices: np.ndarray | int) -> np.ndarray:
        idx = np.asarray(indices, dtype=np.int64).ravel()
        if idx.size and (idx.min() < 0 or idx.max() >= self._capacity):
            raise ValueError(f"SumTree index out of range [0, {self._capacity})")
        return idx


@dataclass(frozen=True)
class FieldSpec:
    """Shape and storage dtype of one observation field.

    ``dtype`` is how the buffer stores the field; samples always come back as float32:
    ``np.uint8`` quantises values in [0, 1] to ``round(x * 255)`` (error <= 1/510 of the range),
    ``np.float16`` keeps about 3 significant digits, ``np.float32`` is exact.
    """

    shape: tuple[int, ...]
    dtype: Any = np.float32

    def __post_init__(self) -> None:
        """Normalise the shape to a tuple and check the dtype is supported."""
        object.__setattr__(self, "shape", tuple(int(s) for s in self.shape))
        dt = np.dtype(self.dtype)
        if dt not in (np.dtype(np.uint8), np.dtype(np.float16), np.dtype(np.float32)):
            raise ValueError(f"FieldSpec dtype must be uint8, float16 or float32, got {dt}")
        object.__setattr__(self, "dtype", dt)

    @property
    def nbytes(self) -> int:
        """Bytes one value of this field takes in storage."""
        return int(np.prod(self.shape, dtype=np.int64)) * self.dtype.itemsize

    def encode(self, x: np.ndarray) -> np.ndarray:
        """Float input -> storage dtype."""
        if self.dtype == np.uint8:
            return np.rint(np.clip(x, 0.0, 1.0) * 255.0).astype(np.uint8)
        return np.asarray(x, dtype=self.dtype)

    def decode(self, x: np.ndarray) -> np.ndarray:
        """Storage dtype -> float32."""
        if self.dtype == np.uint8:
            return x.astype(np.float32) * np.float32(1.0 / 255.0)
        return x.astype(np.float32, copy=False)


def default_obs_spec(
    depth_features: bool = False,
    depth_dtype: Any = np.uint8,
    lidar_dim: int = 128,
    state_dim: int = 5,
    depth_shape: tuple[int, int, int] = (4, 64, 64),
    feature_dim: int = 128,
) -> dict[str, FieldSpec]:
    """The paper's observation as buffer fields.

    ``depth``: the normalised 4 x 64 x 64 stack, stored as uint8 by default (the observation is
    min-max normalised to [0, 1] with a fixed 0.3-10 m range, so one step is 3.8 cm, finer than
    the D435's own noise at range); ``lidar`` (128) and ``state`` (5) as float32. With
    ``depth_features=True`` the depth stack is replaced by the 128-d output of a frozen
    :class:`~uav_fusion_nav_trainer.networks.DepthEncoder` (float32, key ``depth_features``).
    """
    spec: dict[str, FieldSpec] = {"lidar": FieldSpec((lidar_dim,), np.float32)}
    if depth_features:
        spec["depth_features"] = FieldSpec((feature_dim,), np.float32)
    else:
        spec["depth"] = FieldSpec(depth_shape, depth_dtype)
    spec["state"] = FieldSpec((state_dim,), np.float32)
    return spec


class PrioritizedReplayBuffer:
    """Ring buffer of transitions with proportional prioritized sampling.

    Fields: ``obs`` and ``next_obs`` (dicts laid out by ``obs_spec``), ``action`` (float32),
    ``reward`` (float32), ``done`` (bool: *terminated* only — a time-limit truncation is not
    terminal, so its transition still bootstraps from ``next_obs``) and ``nsteps`` (uint8: the
    steps from ``obs`` to ``next_obs``, 1 unless n-step returns are on, :mod:`.nstep`; the target
    discounts by ``gamma**nsteps``).

    Memory, default spec (uint8 depth stack, float32 lidar and state, 2-d action): obs 16,916 B
    (16,384 depth + 512 lidar + 20 state), next_obs 16,916 B, action 8 B, reward 4 B, done 1 B,
    nsteps 1 B, i.e. 33,846 B per transition plus 32-64 B of sum/max tree: about 3.4 GB for 10**5
    transitions (float16 depth: 66,614 B, 6.7 GB). With ``default_obs_spec(depth_features=True)``
    a transition takes 2,102 B (0.21 GB per 10**5). :attr:`nbytes_per_transition` computes it.
    ``next_obs`` is stored in full rather than as an index into the ring: with several envs
    writing interleaved and the terminal observation differing from the reset observation,
    sharing storage would need per-env bookkeeping; the stack's 3-of-4 shared frames are not
    de-duplicated either.

    The tree holds ``p**lam``; ``max()`` of the tree is therefore the current maximum priority
    in that space, which is what a new transition gets (1.0 while the buffer is empty).

    ``sample`` returns indices that stay valid until the slots are overwritten: update
    priorities before adding more transitions (Algorithm 1's order does).
    """

    def __init__(
        self,
        capacity: int,
        obs_spec: Mapping[str, FieldSpec | tuple[tuple[int, ...], Any]],
        action_dim: int = 2,
        lam: float = 0.6,
        eps: float = 1e-6,
        seed: int | None = None,
    ) -> None:
        """Preallocate storage for ``capacity`` transitions.

        ``obs_spec`` maps each observation key to a :class:`FieldSpec` (or a ``(shape, dtype)``
        pair); ``lam`` is the prioritisation exponent (paper's lambda, in [0, 1]; 0 = uniform);
        ``eps`` > 0 keeps every priority positive; ``seed`` seeds the sampler.
        """
        if int(capacity) < 1:
            raise ValueError(f"capacity must be >= 1, got {capacity}")
        if not 0.0 <= lam <= 1.0:
            raise ValueError(f"lam (prioritisation exponent) must be in [0, 1], got {lam}")
        if not eps > 0.0:
            raise ValueError(f"eps must be > 0, got {eps}")
        if int(action_dim) < 1:
            raise ValueError(f"action_dim must be >= 1, got {action_dim}")
        self.capacity = int(capacity)
        self.action_dim = int(action_dim)
        self.lam = float(lam)
        self.eps = float(eps)
        self.obs_spec: dict[str, FieldSpec] = {
            k: v if isinstance(v, FieldSpec) else FieldSpec(*v) for k, v in obs_spec.items()
        }
        if not self.obs_spec:
            raise ValueError("obs_spec must name at least one field")
        n = self.capacity
        self.obs = {k: np.zeros((n, *s.shape), s.dtype) for k, s in self.obs_spec.items()}
        self.next_obs = {k: np.zeros((n, *s.shape), s.dtype) for k, s in self.obs_spec.items()}
        self.action = np.zeros((n, self.action_dim), np.float32)
        self.reward = np.zeros(n, np.float32)
        self.done = np.zeros(n, np.bool_)
        self.nsteps = np.ones(n, np.uint8)
        self.tree = SumTree(n)
        self._pos = 0
        self._size = 0
        self._rng = np.random.default_rng(seed)

    def __len__(self) -> int:
        """Number of transitions stored."""
        return self._size

    @property
    def nbytes_per_transition(self) -> int:
        """Storage bytes of one transition (fields only, without the trees)."""
        obs = sum(s.nbytes for s in self.obs_spec.values())
        return 2 * obs + self.action_dim * 4 + 4 + 1 + 1

    def add(
        self,
        obs: Mapping[str, np.ndarray],
        action: np.ndarray,
        reward: np.ndarray,
        next_obs: Mapping[str, np.ndarray],
        done: np.ndarray,
        nsteps: np.ndarray | None = None,
    ) -> np.ndarray:
        """Store a batch of N transitions (one per env, leading axis N) at max priority.

        ``done`` must be the *terminated* flag (not truncation); ``nsteps`` (default 1) the steps
        from ``obs`` to ``next_obs``, in [1, 255]. Returns the slots written.
        When N exceeds the capacity only the last ``capacity`` transitions are kept.
        """
        action = np.asarray(action, np.float32).reshape(-1, self.action_dim)
        n = action.shape[0]
        reward = np.asarray(reward, np.float32).reshape(n)
        done = np.asarray(done, np.bool_).reshape(n)
        ks = np.ones(n, np.int64) if nsteps is None else np.asarray(nsteps, np.int64).reshape(n)
        if ks.size and (ks.min() < 1 or ks.max() > 255):
            raise ValueError(f"nsteps must be in [1, 255], got {ks.min()}..{ks.max()}")
        self._check_obs(obs, n, "obs")
        self._check_obs(next_obs, n, "next_obs")
        keep = slice(max(0, n - self.capacity), n)
        m = n - keep.start
        slots = (self._pos + np.arange(m)) % self.capacity
        for k, s in self.obs_spec.items():
            self.obs[k][slots] = s.encode(np.asarray(obs[k])[keep])
            self.next_obs[k][slots] = s.encode(np.asarray(next_obs[k])[keep])
        self.action[slots] = action[keep]
        self.reward[slots] = reward[keep]
        self.done[slots] = done[keep]
        self.nsteps[slots] = ks[keep]
        max_p = self.tree.max() if self._size > 0 else 1.0
        self.tree.update(slots, max_p)
        self._pos = int((self._pos + m) % self.capacity)
        self._size = min(self._size + m, self.capacity)
        return slots

    def sample(
        self, batch_size: int, beta: float, as_tensors: bool = True
    ) -> tuple[dict[str, Any], np.ndarray, np.ndarray | torch.Tensor]:
        """Draw ``batch_size`` transitions by stratified proportional sampling.

        Returns ``(batch, indices, weights)``: ``batch`` has ``obs`` / ``next_obs`` (dicts of
        float32, shape ``[B, *field_shape]``), ``action`` ``[B, A]``, ``reward`` ``[B]``,
        ``done`` ``[B]`` (float32 0/1), ``nsteps`` ``[B]`` (float32); torch tensors when
        ``as_tensors`` else numpy. ``indices`` (int64 numpy) go back to
        :meth:`update_priorities`. ``weights`` ``[B]`` float32 are the IS weights
        ``(N * P(i))**-beta / max_j (N * P(j))**-beta``, computed in the equivalent,
        rounding-free form ``(p_min / p_i)**beta`` over the batch's tree priorities ``p``.
        """
        if self._size == 0:
            raise ValueError("sample from an empty replay buffer")
        if batch_size < 1:
            raise ValueError(f"batch_size must be >= 1, got {batch_size}")
        if not 0.0 <= beta <= 1.0:
            raise ValueError(f"beta must be in [0, 1], got {beta}")
        total = self.tree.total()
        segment = total / batch_size
        values = (np.arange(batch_size) + self._rng.random(batch_size)) * segment
        indices = self.tree.find(values)
        p = self.tree.get(indices)
        weights = (p.min() / p) ** beta
        batch = self._gather(indices)
        w32 = weights.astype(np.float32)
        if as_tensors:
            batch = _to_tensors(batch)
            return batch, indices, torch.from_numpy(w32)
        return batch, indices, w32

    def update_priorities(self, indices: np.ndarray, td_errors: np.ndarray | torch.Tensor) -> None:
        """Set ``p_i = |delta_i| + eps`` (stored as ``p_i**lam``) for the sampled ``indices``.

        Raises ``ValueError`` on NaN or infinite TD errors (they would poison the tree).
        """
        if isinstance(td_errors, torch.Tensor):
            td_errors = td_errors.detach().cpu().numpy()
        delta = np.abs(np.asarray(td_errors, np.float64).ravel())
        idx = np.asarray(indices, np.int64).ravel()
        if delta.shape != idx.shape:
            raise ValueError(f"{idx.size} indices but {delta.size} TD errors")
        if not np.all(np.isfinite(delta)):
            raise ValueError("non-finite TD error passed to update_priorities")
        if idx.size and idx.max() >= self._size:
            raise ValueError("update_priorities for a slot that holds no transition")
        self.tree.update(idx, (delta + self.eps) ** self.lam)

    def probabilities(self) -> np.ndarray:
        """Current sampling probability ``P(i)`` of every stored transition (for tests, logs)."""
        p = self.tree.get(np.arange(self._size))
        return p / p.sum()

    def _gather(self, idx: np.ndarray) -> dict[str, Any]:
        return {
            "obs": {k: s.decode(self.obs[k][idx]) for k, s in self.obs_spec.items()},
            "next_obs": {k: s.decode(self.next_obs[k][idx]) for k, s in self.obs_spec.items()},
            "action": self.action[idx],
            "reward": self.reward[idx],
            "done": self.done[idx].astype(np.float32),
            "nsteps": self.nsteps[idx].astype(np.float32),
        }

    def _check_obs(self, obs: Mapping[str, np.ndarray], n: int, name: str) -> None:
        for k, s in self.obs_spec.items():
            if k not in obs:
                raise KeyError(f"{name} lacks field {k!r} (has {sorted(obs)})")
            shape = np.shape(obs[k])
            if shape != (n, *s.shape):
                raise ValueError(f"{name}[{k!r}] has shape {shape}, expected {(n, *s.shape)}")


def _to_tensors(batch: dict[str, Any]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in batch.items():
        if isinstance(v, dict):
            out[k] = {kk: torch.from_numpy(np.ascontiguousarray(vv)) for kk, vv in v.items()}
        else:
            out[k] = torch.from_numpy(np.ascontiguousarray(v))
    return out
