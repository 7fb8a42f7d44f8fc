"""Gymnasium environments over the C++ simulator (``uav_fusion_nav_sim``).

Two environments share one observation and action convention:

* :class:`UavFusionNavEnv` — a single episode at a time, a :class:`gymnasium.Env` registered as
  ``"UavFusionNav-v0"``; for evaluation, tests and tools.
* :class:`UavFusionNavVecEnv` — ``num_envs`` episodes stepped together in C++ (optionally on
  several threads) with same-step autoreset; for the trainer.

Observations
    A dict of float32 arrays in ``[0, 1]``, built by the simulator's one observation builder:
    ``"depth"`` (``SimConfig.depth_shape``, frames x height x width, 4 x 64 x 64 by default),
    ``"lidar"`` (``SimConfig.lidar_size`` values: 128 bins by default, K x 128 with the sim
    config's ``observation.lidar_frames`` K, the last K scans oldest first) and ``"state"``
    (``SimConfig.state_size``: 5, + 2 per ``observation.track_lags`` entry, where the UAV was
    that many decisions ago in its body frame). The ``sensors`` argument selects the paper's
    ablation: ``"fusion"`` (all three keys), ``"depth"`` (depth + state) or ``"lidar"`` (lidar +
    state).

Actions
    The policy acts in ``[-1, 1]^2``: ``action = (a_v, a_w)`` is clipped to ``[-1, 1]`` and
    scaled to the physical command ``(a_v * v_max_mps, a_w * w_max_radps)`` with the limits of the
    simulator config (``uav.v_max_mps``, ``uav.w_max_radps`` in ``config/sim.yaml``). Actions
    containing NaN or infinity raise :class:`ValueError` (they signal a diverged policy; nothing
    is stepped). Both environments scale in float32 the same way, so the same action gives
    bit-identical commands in either.

Episodes
    An episode is fully determined by ``(seed, episode_index)`` (layout, start, goal, sensor
    noise): ``uav_fusion_nav_sim.generate_episode(scenario, seed, index)``. The simulator ends an
    episode by success, collision or leaving the arena (``terminated``) or after
    ``SimConfig.max_decisions`` steps (``truncated``, outcome ``"timeout"``).

The C++ module is imported when this module is imported; source the catkin workspace first
(``source .catkin_ws/devel/setup.bash``).
"""

from __future__ import annotations

import numbers
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.vector.utils import batch_space
from numpy.typing import ArrayLike, NDArray

from uav_fusion_nav_trainer.paths import resolve_config, resolve_scenario
from uav_fusion_nav_trainer.registration import ENV_ID, register_envs

try:
    import uav_fusion_nav_sim as _sim
except ImportError as exc:  # pragma: no cover - depends on the caller's shell
    raise ImportError(
        "cannot import the C++ simulator module uav_fusion_nav_sim; build the catkin workspace "
        "and run `source .catkin_ws/devel/setup.bash` first"
    ) from exc

__all__ = [
    "ENV_ID",
    "OUTCOMES",
    "REWARD_TERMS",
    "SENSOR_KEYS",
    "UavFusionNavEnv",
    "UavFusionNavVecEnv",
    "make_observation_space",
    "scale_actions",
]

#: Outcome names, indexed by the simulator's outcome code (0 = ``"running"``).
OUTCOMES: tuple[str, ...] = tuple(_sim.OUTCOMES)
#: Names of the nine reward terms, in the order of the ``terms`` arrays.
REWARD_TERMS: tuple[str, ...] = tuple(_sim.REWARD_TERMS)
#: Observation keys per ``sensors`` value (the paper's ablation).
SENSOR_KEYS: dict[str, tuple[str, ...]] = {
    "fusion": ("depth", "lidar", "state"),
    "depth": ("depth", "state"),
    "lidar": ("lidar", "state"),
}
#: Names of the entries of ``info["uav_state"]`` (``Simulator.uav_state()`` order).
UAV_STATE_FIELDS: tuple[str, ...] = ("x_m", "y_m", "yaw_rad", "v_mps", "w_radps")

_U64 = 2**64
_RESET_OPTIONS = ("episode_index",)

Observation = dict[str, NDArray[np.float32]]


def _check_sensors(sensors: str) -> tuple[str, ...]:
    """Returns the observation keys for ``sensors``; raises ValueError naming the allowed values."""
    if not isinstance(sensors, str) or sensors not in SENSOR_KEYS:
        allowed = ", ".join(repr(s) for s in SENSOR_KEYS)
        raise ValueError(f"sensors must be one of {allowed}; got {sensors!r}")
    return SENSOR_KEYS[sensors]


def _check_u64(value: Any, what: str) -> int:
    """Checks that ``value`` is an integer in ``[0, 2**64)`` and returns it as ``int``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{what} must be an integer, got {type(value).__name__} {value!r}")
    value = int(value)
    if not 0 <= value < _U64:
        raise ValueError(f"{what} must be in [0, 2**64), got {value}")
    return value


def _check_positive_int(value: Any, what: str) -> int:
    """Checks that ``value`` is an integer >= 1 and returns it as ``int``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < 1:
        raise ValueError(f"{what} must be an integer >= 1, got {value!r}")
    return int(value)


def _load(
    scenario: str | os.PathLike[str], config: str | os.PathLike[str] | None
) -> tuple[Path, Path, Any, Any]:
    """Resolves and loads the simulator config and the scenario (validated by the C++ parsers)."""
    config_path = resolve_config(config)
    scenario_path = resolve_scenario(scenario)
    sim_config = _sim.load_sim_config(str(config_path))
    sim_scenario = _sim.load_scenario(str(scenario_path))
    return config_path, scenario_path, sim_config, sim_scenario


def make_observation_space(sim_config: Any, sensors: str = "fusion") -> spaces.Dict:
    """Builds the single-env observation space for a simulator config and a sensor set.

    Args:
        sim_config: A ``uav_fusion_nav_sim.SimConfig``; the shapes come from its ``depth_shape``
            ``lidar_size`` and ``state_size`` properties.
        sensors: ``"fusion"``, ``"depth"`` or ``"lidar"``.

    Returns:
        A :class:`gymnasium.spaces.Dict` of float32 ``Box(0, 1)`` spaces with the keys
        ``SENSOR_KEYS[sensors]``.

    Raises:
        ValueError: ``sensors`` is not one of the allowed values.
    """
    shapes = {
        "depth": tuple(int(n) for n in sim_config.depth_shape),
        "lidar": (int(sim_config.lidar_size),),
        "state": (int(sim_config.state_size),),
    }
    return spaces.Dict(
        {
            key: spaces.Box(low=0.0, high=1.0, shape=shapes[key], dtype=np.float32)
            for key in _check_sensors(sensors)
        }
    )


def _action_space() -> spaces.Box:
    """The normalised action space ``Box(-1, 1, (2,), float32)``."""
    return spaces.Box(low=-1.0, high=1.0, shape=(2,), dtype=np.float32)


def scale_actions(actions: ArrayLike, scale: NDArray[np.float32]) -> NDArray[np.float32]:
    """Validates, clips and scales normalised actions to physical commands.

    Args:
        actions: Array of shape ``(..., 2)`` with ``(a_v, a_w)`` in ``[-1, 1]``; values outside
            are clipped.
        scale: ``(v_max_mps, w_max_radps)`` as float32, shape ``(2,)``.

    Returns:
        A new C-contiguous float32 array of the same shape: ``clip(actions, -1, 1) * scale``
        (v in m/s, w in rad/s).

    Raises:
        ValueError: The last axis is not 2, or an action is NaN or infinite.
    """
    a = np.asarray(actions, dtype=np.float64)
    if a.ndim == 0 or a.shape[-1] != 2:
        raise ValueError(f"actions must have a last axis of size 2 (a_v, a_w); got {a.shape}")
    if not np.isfinite(a).all():
        bad = np.argwhere(~np.isfinite(a)).tolist()
        raise ValueError(f"action contains NaN or inf at {bad}: {a.tolist()}")
    return np.ascontiguousarray(np.clip(a, -1.0, 1.0).astype(np.float32) * scale)


def _terms_dict(values: Mapping[str, float] | None) -> dict[str, float]:
    """Reward terms as ``{name: float}`` in ``REWARD_TERMS`` order (zeros for None)."""
    if values is None:
        return dict.fromkeys(REWARD_TERMS, 0.0)
    return {name: float(values[name]) for name in REWARD_TERMS}


class UavFusionNavEnv(gymnasium.Env):
    """One UAV navigation episode at a time on the C++ simulator (``"UavFusionNav-v0"``).

    Observation space:
        ``spaces.Dict`` of float32 ``Box(0, 1)``: ``"depth"`` with ``SimConfig.depth_shape``
        (fusion and depth only), ``"lidar"`` with ``(SimConfig.lidar_size,)`` (fusion and lidar
        only), and ``"state"`` with ``(SimConfig.state_size,)`` (always). Observations are new
        arrays each call (never views into the simulator).

    Action space:
        ``Box(-1, 1, (2,), float32)``. The policy acts in ``[-1, 1]``: the action is clipped and
        scaled to ``(v, w) = (a_v * v_max_mps, a_w * w_max_radps)`` from the config; see
        :meth:`action_to_command`. NaN or infinite actions raise :class:`ValueError`.

    Seeding and episodes:
        An episode is ``(seed, episode_index)``. ``reset(seed=s)`` starts episode 0 of seed
        ``s``; each later ``reset()`` without a seed starts the next index (1, 2, ...).
        ``reset(options={"episode_index": k})`` starts episode ``k`` exactly (of the new seed if
        one is given, else of the current one) and later resets continue with ``k + 1``. The
        first ``reset()`` without any seed uses the constructor's ``seed`` or, if that is None,
        a random 63-bit seed drawn from ``self.np_random``.

    Info (from ``reset`` and ``step``):
        ``outcome`` (name from :data:`OUTCOMES`, ``"running"`` until the episode ends),
        ``terms`` (``{name: float}``, the nine reward terms of the step; zeros after reset),
        ``step`` (decisions taken in the episode), ``seed``, ``episode_index``,
        ``episode_return``, ``distance_to_goal_m``, ``min_obstacle_range_m``, ``path_length_m``,
        ``uav_state`` (``{"x_m", "y_m", "yaw_rad", "v_mps", "w_radps"}``).

    Args:
        scenario: Scenario name (``"training"``, ``"mission_1"``, ...; see
            :func:`uav_fusion_nav_trainer.paths.available_scenarios`) or path to a scenario file.
        config: Path to the simulator config; None gives the repository's ``config/sim.yaml``.
        sensors: ``"fusion"``, ``"depth"`` or ``"lidar"``.
        seed: Episode seed for the first ``reset()`` that passes no seed.
        render_mode: Only None (the environment does not render).

    Raises:
        ValueError: Invalid ``sensors``, ``seed`` or ``render_mode``; invalid config or scenario
            contents (the simulator's ``ConfigError``, a ValueError subclass).
        TypeError: A non-integer ``seed``.
        FileNotFoundError: Unknown scenario (lists the available ones) or missing config file.
    """

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(
        self,
        scenario: str | os.PathLike[str] = "training",
        config: str | os.PathLike[str] | None = None,
        sensors: str = "fusion",
        seed: int | None = None,
        render_mode: str | None = None,
    ) -> None:
        if render_mode is not None:
            raise ValueError(
                f"UavFusionNavEnv does not render; render_mode must be None, "
                f"got {render_mode!r}"
            )
        self.render_mode = None
        self.sensors = sensors
        self._keys = _check_sensors(sensors)
        self._default_seed = None if seed is None else _check_u64(seed, "seed")
        self.config_path, self.scenario_path, self.sim_config, self.sim_scenario = _load(
            scenario, config
        )
        self._sim = _sim.Simulator(self.sim_config, self.sim_scenario)
        self.observation_space = make_observation_space(self.sim_config, sensors)
        self.action_space = _action_space()
        self._scale = np.array(
            [self.sim_config.v_max_mps, self.sim_config.w_max_radps], dtype=np.float32
        )
        self._seed: int | None = None
        self._episode_index: int | None = None
        self._next_index = 0
        self._done = True

    # -- properties ---------------------------------------------------------------------------
    @property
    def simulator(self) -> Any:
        """The underlying ``uav_fusion_nav_sim.Simulator`` (read it; do not step or reset it)."""
        return self._sim

    @property
    def episode_seed(self) -> int | None:
        """Seed of the current episode (None before the first reset)."""
        return self._seed

    @property
    def episode_index(self) -> int | None:
        """Index of the current episode within its seed (None before the first reset)."""
        return self._episode_index

    @property
    def action_scale(self) -> NDArray[np.float32]:
        """``(v_max_mps, w_max_radps)`` that a ``[-1, 1]`` action is multiplied by (a copy)."""
        return self._scale.copy()

    # -- gymnasium API ------------------------------------------------------------------------
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Observation, dict[str, Any]]:
        """Starts an episode.

        Args:
            seed: New episode seed (restarts the episode index at 0), or None to continue.
            options: Optional ``{"episode_index": k}`` to start episode ``k`` exactly.

        Returns:
            ``(observation, info)``.

        Raises:
            ValueError: Unknown option, or a seed/index outside ``[0, 2**64)``.
            TypeError: A non-integer seed or index.
        """
        options = dict(options or {})
        unknown = sorted(set(options) - set(_RESET_OPTIONS))
        if unknown:
            raise ValueError(f"unknown reset options {unknown}; allowed: {list(_RESET_OPTIONS)}")
        index = options.get("episode_index")
        if index is not None:
            index = _check_u64(index, "options['episode_index']")
        if seed is not None:
            seed = _check_u64(seed, "seed")
            super().reset(seed=seed)
            self._seed, self._next_index = seed, 0
        elif self._seed is None:
            if self._default_seed is not None:
                super().reset(seed=self._default_seed)
                self._seed = self._default_seed
            else:
                super().reset()
                self._seed = int(self.np_random.integers(0, 2**63))
            self._next_index = 0
        if index is None:
            index = self._next_index
        self._sim.reset(self._seed, index)
        self._episode_index = index
        self._next_index = (index + 1) % _U64
        self._done = False
        return self._observation(), self._info(0, None)

    def step(self, action: ArrayLike) -> tuple[Observation, float, bool, bool, dict[str, Any]]:
        """Applies one action for one decision period (``SimConfig.decision_period_s``).

        Args:
            action: ``(a_v, a_w)`` in ``[-1, 1]`` (clipped), shape ``(2,)``.

        Returns:
            ``(observation, reward, terminated, truncated, info)``; ``reward`` is the sum of
            ``info["terms"]``.

        Raises:
            ValueError: Wrong shape, or NaN/inf in the action.
            RuntimeError: No reset since construction or since the episode ended.
        """
        command = self.action_to_command(action)
        if self._done:
            raise RuntimeError("step() needs a running episode: call reset() first")
        result = self._sim.step(float(command[0]), float(command[1]))
        terminated = bool(result["terminated"])
        truncated = bool(result["truncated"])
        self._done = terminated or truncated
        info = self._info(int(result["outcome"]), result["terms"])
        return self._observation(), float(result["reward"]), terminated, truncated, info

    def action_to_command(self, action: ArrayLike) -> NDArray[np.float32]:
        """Maps a normalised action to the physical command the simulator receives.

        Args:
            action: ``(a_v, a_w)``, shape ``(2,)``; clipped to ``[-1, 1]``.

        Returns:
            float32 ``(v_mps, w_radps)`` = ``clip(action, -1, 1) * (v_max_mps, w_max_radps)``.

        Raises:
            ValueError: Wrong shape, or NaN/inf in the action.
        """
        if np.shape(action) != (2,):
            raise ValueError(f"action must have shape (2,) (a_v, a_w); got {np.shape(action)}")
        return scale_actions(action, self._scale)

    def close(self) -> None:
        """Nothing to release beyond the simulator object (freed with the env); idempotent."""
        self._done = True

    # -- helpers ------------------------------------------------------------------------------
    def _observation(self) -> Observation:
        obs = self._sim.observation()
        return {key: obs[key] for key in self._keys}

    def _info(self, outcome: int, terms: Mapping[str, float] | None) -> dict[str, Any]:
        sim = self._sim
        return {
            "outcome": OUTCOMES[outcome],
            "terms": _terms_dict(terms),
            "step": int(sim.step_count),
            "seed": self._seed,
            "episode_index": self._episode_index,
            "episode_return": float(sim.episode_return),
            "distance_to_goal_m": float(sim.distance_to_goal_m),
            "min_obstacle_range_m": float(sim.min_obstacle_range_m),
            "path_length_m": float(sim.path_length_m),
            "uav_state": dict(zip(UAV_STATE_FIELDS, map(float, sim.uav_state()), strict=True)),
        }


class UavFusionNavVecEnv:
    """``num_envs`` episodes stepped together by the C++ ``BatchSimulator``, for the trainer.

    This is a plain class, not a :class:`gymnasium.vector.VectorEnv`: Gymnasium 1.0's vector API
    defines next-step autoreset (the reset happens on the call after ``done``), and its vector
    wrappers rely on that, whereas the batch simulator resets finished envs within the same step.
    It offers the same attributes (``num_envs``, ``single_observation_space``,
    ``single_action_space``, ``observation_space``, ``action_space``, ``metadata``) and the same
    ``reset``/``step``/``close`` signatures.

    Episodes: env ``i`` runs episodes ``i, i + N, i + 2N, ...`` of the seed (``N = num_envs``),
    so the set of episodes does not depend on the number of threads, and env ``i``'s episode
    ``k`` is the same episode that ``UavFusionNavEnv`` plays after
    ``reset(seed=seed, options={"episode_index": k})``.

    Same-step autoreset: when env ``i`` finishes in a step (``terminated | truncated``), the
    returned observation row ``i`` is already the first observation of its next episode, and
    ``info["final_obs"]`` row ``i`` holds the last observation of the finished one.

    Copies vs views: every array returned by :meth:`reset` and :meth:`step` (observations,
    rewards, flags and all of ``info``) is a fresh copy, safe to keep across steps; the
    observations are copied once per step. The raw ``BatchSimulator`` arrays
    (``self.batch.depth``, ...) are views that the next step overwrites.

    ``step`` info (all arrays with a leading axis ``N``):
        ``done`` (bool, ``terminated | truncated``); ``final_obs`` (dict like the
        observation: the observation that ends this step's transition — the finished episode's
        last observation where ``done``, a copy of the returned observation elsewhere, so it can
        be stored as the next observation without masking); ``outcome`` (uint8 codes into
        :data:`OUTCOMES`, nonzero only where ``done``); ``terms`` (float32 ``[N, 9]``, the
        step's reward terms in :data:`REWARD_TERMS` order); ``episode_return`` (float32, return
        of the episode this step belongs to, up to and including the step — the final return
        where ``done``); ``episode_steps`` (int32, its decision count likewise);
        ``episode_index`` (uint64, the index of the episode this step belongs to);
        ``next_episode_index`` (uint64, the episode each env is in after the step).

    Args:
        num_envs: Number of environments N >= 1.
        scenario: Scenario name or path (see :class:`UavFusionNavEnv`).
        config: Simulator config path; None gives ``config/sim.yaml``.
        sensors: ``"fusion"``, ``"depth"`` or ``"lidar"``; selects the returned keys (the
            simulator computes all sensors either way).
        num_threads: Threads the batch simulator steps the envs on (results do not depend on it).
        seed: Seed for the first ``reset()`` that passes no seed.

    Raises:
        ValueError: Invalid ``num_envs``, ``num_threads``, ``sensors`` or ``seed``.
        FileNotFoundError: Unknown scenario or missing config.
    """

    metadata: dict[str, Any] = {"render_modes": [], "autoreset_mode": "same-step"}
    render_mode = None
    spec = None

    def __init__(
        self,
        num_envs: int,
        scenario: str | os.PathLike[str] = "training",
        config: str | os.PathLike[str] | None = None,
        sensors: str = "fusion",
        num_threads: int = 1,
        seed: int | None = None,
    ) -> None:
        self.num_envs = _check_positive_int(num_envs, "num_envs")
        self.num_threads = _check_positive_int(num_threads, "num_threads")
        self.sensors = sensors
        self._keys = _check_sensors(sensors)
        self._default_seed = None if seed is None else _check_u64(seed, "seed")
        self.config_path, self.scenario_path, self.sim_config, self.sim_scenario = _load(
            scenario, config
        )
        self.batch = _sim.BatchSimulator(
            self.sim_config, self.sim_scenario, self.num_envs, self.num_threads
        )
        self.single_observation_space = make_observation_space(self.sim_config, sensors)
        self.single_action_space = _action_space()
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._scale = np.array(
            [self.sim_config.v_max_mps, self.sim_config.w_max_radps], dtype=np.float32
        )
        # The batch simulator's arrays are fixed members, overwritten in place each step.
        self._obs_views = {key: getattr(self.batch, key) for key in self._keys}
        self._final_views = {key: getattr(self.batch, f"final_{key}") for key in self._keys}
        self._seed: int | None = None
        self._rng: np.random.Generator | None = None
        self.closed = False

    @property
    def episode_seed(self) -> int | None:
        """Seed of the current batch of episodes (None before the first reset)."""
        return self._seed

    @property
    def action_scale(self) -> NDArray[np.float32]:
        """``(v_max_mps, w_max_radps)`` that a ``[-1, 1]`` action is multiplied by (a copy)."""
        return self._scale.copy()

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Observation, dict[str, Any]]:
        """Restarts every env: env ``i`` starts episode ``i`` of the seed.

        Args:
            seed: Episode seed. None uses, on the first reset, the constructor's seed (or a
                random one), and on later resets a new seed drawn from a generator seeded with
                the last explicit seed, so unseeded resets never replay the same episodes but
                stay reproducible.
            options: Not supported; must be None or empty.

        Returns:
            ``(observation, info)`` with ``info = {"seed": int, "episode_index": uint64 [N]}``.

        Raises:
            ValueError: Non-empty ``options``, or a seed outside ``[0, 2**64)``.
        """
        if options:
            raise ValueError(f"UavFusionNavVecEnv.reset takes no options, got {options!r}")
        if seed is not None:
            seed = _check_u64(seed, "seed")
            self._rng = np.random.default_rng(seed)
        elif self._rng is None:
            if self._default_seed is not None:
                seed = self._default_seed
            else:
                seed = int(np.random.default_rng().integers(0, 2**63))
            self._rng = np.random.default_rng(seed)
        else:
            seed = int(self._rng.integers(0, 2**63))
        self.batch.reset(seed)
        self._seed = seed
        info = {"seed": seed, "episode_index": self.batch.episode_index.copy()}
        return self._copy_obs(), info

    def step(
        self, actions: ArrayLike
    ) -> tuple[
        Observation, NDArray[np.float32], NDArray[np.bool_], NDArray[np.bool_], dict[str, Any]
    ]:
        """Steps every env by one decision, auto-resetting finished envs in the same step.

        Args:
            actions: ``[N, 2]`` array of ``(a_v, a_w)`` in ``[-1, 1]`` (clipped).

        Returns:
            ``(observation, reward [N] float32, terminated [N] bool, truncated [N] bool,
            info)``; see the class docstring for ``info``.

        Raises:
            ValueError: Wrong shape, or NaN/inf in an action (no env is stepped).
            RuntimeError: ``reset()`` was never called, or the env is closed.
        """
        commands = self.actions_to_commands(actions)
        if self._seed is None or self.closed:
            raise RuntimeError("step() needs reset() first (and an open env)")
        batch = self.batch
        episode_index = batch.episode_index.copy()
        batch.step(commands)
        obs = self._copy_obs()
        terminated = batch.terminated.copy()
        truncated = batch.truncated.copy()
        done = terminated | truncated
        final_obs = {key: value.copy() for key, value in obs.items()}
        if done.any():
            for key, view in self._final_views.items():
                final_obs[key][done] = view[done]
        info = {
            "done": done,
            "final_obs": final_obs,
            "outcome": batch.outcome.copy(),
            "terms": batch.terms.copy(),
            "episode_return": batch.episode_return.copy(),
            "episode_steps": batch.steps.copy(),
            "episode_index": episode_index,
            "next_episode_index": batch.episode_index.copy(),
        }
        return obs, batch.reward.copy(), terminated, truncated, info

    def actions_to_commands(self, actions: ArrayLike) -> NDArray[np.float32]:
        """Maps ``[N, 2]`` normalised actions to the physical commands (float32 m/s, rad/s).

        Raises:
            ValueError: Shape other than ``(num_envs, 2)``, or NaN/inf in an action.
        """
        if np.shape(actions) != (self.num_envs, 2):
            raise ValueError(
                f"actions must have shape ({self.num_envs}, 2); got {np.shape(actions)}"
            )
        return scale_actions(actions, self._scale)

    def close(self) -> None:
        """Marks the env closed (``step`` then raises); idempotent."""
        self.closed = True

    def __repr__(self) -> str:
        return (
            f"UavFusionNavVecEnv(num_envs={self.num_envs}, scenario={self.sim_scenario.name!r}, "
            f"sensors={self.sensors!r}, num_threads={self.num_threads})"
        )

    def _copy_obs(self) -> Observation:
        return {key: view.copy() for key, view in self._obs_views.items()}


register_envs()
