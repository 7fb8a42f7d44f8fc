"""``uav-fusion-train``: trains SAC-P or a baseline (SAC, TD3, DDPG, PPO) on the C++ simulator.

    uav-fusion-train --algo sacp --config trainer/configs/sacp.yaml --seed 0 \\
        --steps 150000 --sensors fusion --out runs/sacp_s0

Pipeline: (1) pre-train the depth CNN as an autoencoder on simulator frames and freeze it
(skipped for ``--sensors lidar``, or reused from ``--encoder`` / an earlier run in ``--out``);
(2) the algorithm on N vectorised C++ envs with the frozen 128-d depth features, LiDAR bins and
state: off-policy methods (SAC-P, SAC, TD3, DDPG) through one replay buffer (prioritized for
SAC-P, uniform otherwise), PPO through on-policy rollouts; (3) periodic evaluation of the
deterministic policy on held-out training-distribution episodes (a seed disjoint from
training); (4) TensorBoard and CSV logs, checkpoints that ``--resume`` continues from, and a
TorchScript export with manifest at the end.

Resume restores networks, optimisers, temperature, replay buffer, counters and random states
(PPO: its rollout in progress restarts);
the environments restart at fresh episodes (an episode in flight at the checkpoint is dropped).
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import json
import pickle
import sys
import time
from collections import deque
from pathlib import Path
from typing import Any

import numpy as np
import torch
import yaml
from tqdm import tqdm

from .encoder_pretrain import PretrainConfig, pretrain_encoder
from .envs import OUTCOMES, REWARD_TERMS, UavFusionNavVecEnv
from .evaluate import run_episodes
from .networks import DepthEncoder, bin_offsets, free_travel
from .nstep import NStepAccumulator
from .paths import default_sim_config
from .per import PrioritizedReplayBuffer, default_obs_spec, linear_schedule
from .ppo import PPO, PPOConfig, RolloutBuffer
from .sac_p import SACP, SACPConfig
from .td3 import TD3, TD3Config

__all__ = ["TrainConfig", "evaluate", "main", "train"]

EVAL_SEED_OFFSET = 1_000_003  #: evaluation seed = training seed + this (disjoint episodes)


@dataclasses.dataclass
class TrainConfig:
    """The ``train`` section of a config file."""

    scenario: str = "training"
    num_envs: int = 8
    total_steps: int = 150_000
    learning_starts: int = 4_000
    updates_per_step: float = 0.5
    eval_every: int = 10_000
    eval_episodes: int = 64
    checkpoint_every: int = 20_000
    log_every: int = 2_000
    warmup_forward: bool = False  #: warm-up actions draw v in [0, 1] (forward) instead of [-1, 1]
    #: warm-up decision maker: "uniform" (random actions) or "oracle" (the feasibility oracle's
    #: commands on the true layout plus Gaussian noise: demonstrations in the replay buffer)
    warmup_policy: str = "uniform"
    warmup_noise: float = 0.2  #: std of the noise added to oracle actions (action units)
    #: envs of the batch (the first N) that the noisy oracle keeps flying after the warm-up, so
    #: demonstrations stay a steady share (N / num_envs) of the replay (0: warm-up only)
    demo_envs: int = 0
    sim_config: str | None = None  #: simulator config file (None: the repo's config/sim.yaml)
    sim_overrides: dict | None = None  #: merged onto sim_config, e.g. {reward: {c_d: 10}}
    #: held-out scenarios (families training never sees) evaluated beside ``scenario`` at each
    #: evaluation; their mean success rate selects ``actor_best.pt`` (model selection)
    validation: list[str] | None = None
    validation_episodes: int = 48  #: episodes per validation scenario and evaluation


def _dataclass_from(cls: type, d: dict[str, Any] | None, section: str) -> Any:
    d = dict(d or {})
    names = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(d) - names)
    if unknown:
        raise ValueError(
            f"config section '{section}': unknown keys {unknown}; known: {sorted(names)}"
        )
    if "hidden" in d:
        d["hidden"] = tuple(d["hidden"])
    return cls(**d)


#: algorithm -> (config section, hyper-parameter dataclass)
ALGOS: dict[str, tuple[str, type]] = {
    "sacp": ("sac", SACPConfig),
    "sac": ("sac", SACPConfig),
    "td3": ("td3", TD3Config),
    "ddpg": ("td3", TD3Config),
    "ppo": ("ppo", PPOConfig),
}


def default_config(algo: str) -> Path:
    """The shipped config file of ``algo`` (trainer/configs/ALGO.yaml)."""
    return Path(__file__).resolve().parents[1] / "configs" / f"{algo}.yaml"


def load_config(
    path: Path, algo: str | None = None
) -> tuple[str, Any, PretrainConfig, TrainConfig]:
    """Reads a trainer config file (see trainer/configs/); ``algo`` overrides the file's.

    Returns ``(algo, agent config, encoder config, train config)``. SAC takes SAC-P's section
    with uniform replay, DDPG TD3's section with one critic, no target smoothing and no delay.
    """
    raw = yaml.safe_load(Path(path).read_text()) or {}
    sections = {name for name, _ in ALGOS.values()}
    unknown = sorted(set(raw) - {"algo", "encoder", "train"} - sections)
    if unknown:
        raise ValueError(f"{path}: unknown sections {unknown}")
    algo = algo or raw.get("algo", "sacp")
    if algo not in ALGOS:
        raise ValueError(f"{path}: algo {algo!r} is not one of {sorted(ALGOS)}")
    section, cls = ALGOS[algo]
    if section not in raw and raw.get("algo", algo) != algo:
        raise ValueError(
            f"{path} is a {raw.get('algo')} config without a '{section}' section for {algo}; "
            f"use {default_config(algo)}"
        )
    agent_cfg = _dataclass_from(cls, raw.get(section), section)
    if algo == "sac":
        agent_cfg.prioritized = False
    if algo == "ddpg":
        agent_cfg.twin, agent_cfg.policy_delay, agent_cfg.target_noise = False, 1, 0.0
    return (
        algo,
        agent_cfg,
        _dataclass_from(PretrainConfig, raw.get("encoder"), "encoder"),
        _dataclass_from(TrainConfig, raw.get("train"), "train"),
    )


def merged_sim_config(tcfg: TrainConfig) -> dict:
    """The simulator config a run trains on: ``tcfg.sim_config`` (default config/sim.yaml) with
    ``tcfg.sim_overrides`` merged section by section."""
    sim_cfg = yaml.safe_load(Path(tcfg.sim_config or default_sim_config()).read_text())
    for section, values in (tcfg.sim_overrides or {}).items():
        sim_cfg.setdefault(section, {}).update(values)
    return sim_cfg


class FeatureObs:
    """Env observation -> the agent's observation (depth stack replaced by frozen CNN features;
    with a LiDAR clearance, the bins' free travel computed once here and cached in the replay
    buffer as ``lidar_free`` instead of in every forward pass of an update)."""

    def __init__(
        self, encoder: DepthEncoder | None, sensors: str, lidar_clearance: float = 0.0
    ) -> None:
        """``encoder`` is None for LiDAR-only agents."""
        self.sensors = sensors
        self.lidar_clearance = lidar_clearance if sensors in ("fusion", "lidar") else 0.0
        self.encoder = None
        if encoder is not None and sensors in ("fusion", "depth"):
            self.encoder = torch.jit.freeze(torch.jit.script(encoder.eval()))

    @torch.no_grad()
    def __call__(self, obs: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        """Numpy dict in, numpy dict out (keys ``lidar``/``depth_features``/``state``)."""
        out = {k: v for k, v in obs.items() if k != "depth"}
        if self.encoder is not None:
            out["depth_features"] = self.encoder(torch.from_numpy(obs["depth"])).numpy()
        if self.lidar_clearance > 0:
            lidar = torch.from_numpy(obs["lidar"])
            tables = bin_offsets(lidar.shape[1])
            out["lidar_free"] = free_travel(lidar, self.lidar_clearance, *tables).numpy()
        return out


def _tensors(obs: dict[str, np.ndarray]) -> dict[str, torch.Tensor]:
    return {k: torch.from_numpy(np.ascontiguousarray(v)) for k, v in obs.items()}


def evaluate(
    agent: SACP | TD3 | PPO,
    features: FeatureObs,
    scenario: str,
    sensors: str,
    seed: int,
    episodes: int,
    num_envs: int = 8,
    sim_config: str | None = None,
) -> dict[str, float]:
    """The deterministic policy on episodes ``0..episodes-1`` of ``(scenario, seed)``."""
    return run_episodes(
        lambda obs: agent.act(_tensors(features(obs)), deterministic=True),
        scenario,
        seed,
        episodes,
        num_envs,
        sensors,
        sim_config,
    )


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
            actions = rng.uniform(-1, 1, (self.tcfg.num_envs, 2)).astype(np.float32)
            if self.tcfg.warmup_forward or getattr(self.agent.cfg, "forward_only", False):
                actions[:, 0] = np.abs(actions[:, 0])
            return actions
        return self.agent.act(_tensors(fobs))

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

    def __init__(self, agent: PPO, obs_shapes: dict[str, tuple[int, ...]], num_envs: int) -> None:
        """Preallocate the rollout."""
        self.agent = agent
        self.rollout = RolloutBuffer(agent.cfg.n_steps, num_envs, obs_shapes)
        self._pending: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        self._last_next: dict[str, np.ndarray] | None = None

    def act(self, fobs: dict[str, np.ndarray], step: int, rng: np.random.Generator) -> np.ndarray:
        """A sample of the current policy (its ``u``, log-prob and value kept for the rollout)."""
        action, u, logp, value = self.agent.explore(_tensors(fobs))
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
            r[cut] += cfg.gamma * self.agent.values(_tensors(final))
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
        ro.next_values[-1] = self.agent.values(_tensors(self._last_next))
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


def _save_checkpoint(path: Path, state: dict[str, Any]) -> None:
    tmp = path.with_suffix(".tmp")
    with tmp.open("wb") as f:
        pickle.dump(state, f, protocol=pickle.HIGHEST_PROTOCOL)
    tmp.replace(path)


def train(args: argparse.Namespace) -> dict[str, Any]:
    """Runs one training job (see the module docstring); returns the final summary."""
    config = args.config or default_config(args.algo or "sacp")
    algo, agent_cfg, enc_cfg, tcfg = load_config(config, args.algo)
    if args.steps:
        tcfg.total_steps = args.steps
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    torch.set_num_threads(1)  # OpenMP and OpenBLAS threads fight on 2 cores (ARCHITECTURE.md)
    torch.manual_seed(args.seed)
    rng = np.random.default_rng(args.seed)
    (out / "config.json").write_text(
        json.dumps(
            {
                "algo": algo,
                "sensors": args.sensors,
                "seed": args.seed,
                "agent": agent_cfg.to_dict(),
                "encoder": dataclasses.asdict(enc_cfg),
                "train": dataclasses.asdict(tcfg),
                "config_file": str(config),
            },
            indent=2,
        )
    )

    # The simulator config this run trains on, overrides applied, kept with the run.
    sim_cfg = merged_sim_config(tcfg)
    tcfg.sim_config = str(out / "sim.yaml")
    Path(tcfg.sim_config).write_text(yaml.safe_dump(sim_cfg, sort_keys=False))

    encoder = None
    if args.sensors in ("fusion", "depth"):
        enc_path = Path(args.encoder) if args.encoder else out / "encoder.pt"
        encoder = DepthEncoder()
        if enc_path.exists():
            encoder.load_state_dict(torch.load(enc_path))
            print(f"[train] depth encoder: loaded {enc_path}")
            if enc_path.resolve() != (out / "encoder.pt").resolve():  # keep the run self-contained
                torch.save(encoder.state_dict(), out / "encoder.pt")
        else:
            encoder, m = pretrain_encoder(enc_cfg, args.seed, out, show_progress=not args.quiet)
            print(
                f"[train] depth encoder pre-trained: val MSE {m['val_mse']:.5f} "
                f"(mean predictor {m['val_mse_mean_predictor']:.5f}) in {m['total_s']:.0f} s"
            )
    lidar_clearance = float(getattr(agent_cfg, "lidar_clearance", 0.0))
    features = FeatureObs(encoder, args.sensors, lidar_clearance)

    spec = {
        k: v
        for k, v in default_obs_spec(depth_features=True).items()
        if k != "depth_features" or features.encoder is not None
    }
    if args.sensors == "depth":
        spec.pop("lidar")
    elif features.lidar_clearance > 0:
        spec["lidar_free"] = spec["lidar"]
    learner: OffPolicyLearner | OnPolicyLearner
    if algo == "ppo":
        agent = PPO(agent_cfg, args.sensors, depth_features=True)
        learner = OnPolicyLearner(agent, {k: v.shape for k, v in spec.items()}, tcfg.num_envs)
    else:
        if algo in ("sacp", "sac"):
            agent = SACP(agent_cfg, args.sensors, depth_features=True)
            prioritized = agent_cfg.prioritized
        else:
            agent = TD3(agent_cfg, args.sensors, depth_features=True)
            prioritized = False
        buffer = PrioritizedReplayBuffer(
            agent_cfg.buffer_size,
            spec,
            lam=agent_cfg.per_lambda if prioritized else 0.0,
            eps=agent_cfg.per_eps if prioritized else 1e-6,
            seed=args.seed,
        )
        learner = OffPolicyLearner(agent, buffer, tcfg, agent_cfg.per_beta0 if prioritized else 1.0)
    step, episodes = 0, 0
    best_val_sr = -1.0  # mean validation success of actor_best.pt
    history: deque[tuple[int, float]] = deque(maxlen=100)  # (success, return) of recent episodes
    ckpt_path = out / "checkpoint.pkl"
    if args.resume and ckpt_path.exists():
        with ckpt_path.open("rb") as f:
            ck = pickle.load(f)
        if "learner" not in ck:  # checkpoints written before the learners (SAC-P, SAC only)
            ck["learner"] = {k: ck[k] for k in ("agent", "buffer", "n_updates_due")}
        learner.load_state_dict(ck["learner"])
        step, episodes = ck["step"], ck["episodes"]
        history = deque(ck["history"], maxlen=100)
        rng = ck["rng"]
        torch.set_rng_state(ck["torch_rng"])
        best_val_sr = ck.get("best_val_sr", -1.0)
        print(f"[train] resumed from {ckpt_path} at step {step}")

    env = UavFusionNavVecEnv(
        tcfg.num_envs,
        scenario=tcfg.scenario,
        config=tcfg.sim_config,
        sensors=args.sensors,
        seed=args.seed,
    )
    obs, _ = env.reset(seed=args.seed + 7919 * (step // max(1, tcfg.num_envs)))
    fobs = features(obs)
    if tcfg.warmup_policy not in ("uniform", "oracle"):
        raise ValueError(f"train.warmup_policy {tcfg.warmup_policy!r} is not uniform or oracle")
    if not 0 <= tcfg.demo_envs < tcfg.num_envs or (tcfg.demo_envs and algo == "ppo"):
        raise ValueError(
            f"train.demo_envs {tcfg.demo_envs} must be in [0, num_envs) and 0 for ppo (on-policy)"
        )
    oracle_warmup = tcfg.warmup_policy == "oracle" and algo != "ppo"
    warmup = (
        OracleWarmup(
            env, tcfg.warmup_noise, 0.0 if getattr(agent_cfg, "forward_only", False) else -1.0
        )
        if (oracle_warmup and step < tcfg.learning_starts) or tcfg.demo_envs
        else None
    )
    csv_file = (out / "progress.csv").open("a", newline="")
    writer = csv.writer(csv_file)
    if csv_file.tell() == 0:
        writer.writerow(
            [
                "step",
                "wall_s",
                "episodes",
                "train_success_rate",
                "train_return",
                "eval_success_rate",
                "eval_collision_rate",
                "eval_return",
                "eval_ats",
                "alpha",
                "loss_critic",
                "loss_actor",
                "env_steps_per_s",
                "updates_per_s",
                *[f"term_{t}" for t in REWARD_TERMS],
            ]
        )
    try:
        from torch.utils.tensorboard import SummaryWriter

        tb = SummaryWriter(str(out / "tb"))
    except ImportError:  # tensorboard missing: CSV only
        tb = None
    t_start = time.monotonic()
    t_env = t_upd = 0.0
    upd_done = 0
    metrics: dict[str, float] = {}
    terms_sum = np.zeros(len(REWARD_TERMS))
    eval_result: dict[str, float] = {}
    next_eval = (step // tcfg.eval_every + 1) * tcfg.eval_every
    next_ckpt = (step // tcfg.checkpoint_every + 1) * tcfg.checkpoint_every
    next_log = step + tcfg.log_every
    bar = tqdm(
        total=tcfg.total_steps,
        initial=step,
        desc=f"{algo} {args.sensors}",
        unit="step",
        disable=args.quiet,
        smoothing=0.05,
    )
    while step < tcfg.total_steps:
        t0 = time.monotonic()
        if oracle_warmup and step < tcfg.learning_starts:
            actions = warmup.act(rng)
        else:
            actions = learner.act(fobs, step, rng)
            if tcfg.demo_envs:
                actions[: tcfg.demo_envs] = warmup.act(rng, tcfg.demo_envs)
        next_obs, reward, terminated, truncated, info = env.step(actions)
        if warmup is not None and info["done"].any():
            warmup.replan(info["done"])
        fnext = features(next_obs)
        ffinal = {k: v.copy() for k, v in fnext.items()}
        done = info["done"]
        if done.any():  # the finished episodes' last observations
            final = {k: v[done] for k, v in info["final_obs"].items()}
            for k, v in features(final).items():
                ffinal[k][done] = v
        learner.observe(fobs, actions, reward, fnext, ffinal, terminated, truncated)
        terms_sum += info["terms"].sum(axis=0)
        for i in np.flatnonzero(done):
            episodes += 1
            if i < tcfg.demo_envs:  # demonstrations: not the learner's success
                continue
            history.append(
                (
                    int(info["outcome"][i] == OUTCOMES.index("success")),
                    float(info["episode_return"][i]),
                )
            )
        fobs = fnext
        step += tcfg.num_envs
        bar.update(tcfg.num_envs)
        t1 = time.monotonic()
        t_env += t1 - t0
        n_upd, m = learner.learn(step, rng)
        if n_upd:
            metrics = m
            upd_done += n_upd
            t_upd += time.monotonic() - t1
        if step >= next_eval or step >= tcfg.total_steps:
            eval_result = evaluate(
                agent,
                features,
                tcfg.scenario,
                args.sensors,
                args.seed + EVAL_SEED_OFFSET,
                tcfg.eval_episodes,
                tcfg.num_envs,
                tcfg.sim_config,
            )
            next_eval += tcfg.eval_every
            val = {
                name: evaluate(
                    agent,
                    features,
                    name,
                    args.sensors,
                    args.seed + EVAL_SEED_OFFSET,
                    tcfg.validation_episodes,
                    tcfg.num_envs,
                    tcfg.sim_config,
                )
                for name in tcfg.validation or []
            }
            val_sr = float(np.mean([m["SR"] for m in val.values()])) if val else eval_result["SR"]
            if val_sr >= best_val_sr:
                best_val_sr = val_sr
                torch.save(agent.actor.state_dict(), out / "actor_best.pt")
            with (out / "eval.jsonl").open("a") as f:
                f.write(json.dumps({"step": step, "train": eval_result, "validation": val}) + "\n")
            tqdm.write(
                f"[eval] step {step}: success {eval_result['SR']:.2f} "
                f"collision {eval_result['CR']:.2f} "
                f"return {eval_result['return']:.1f} ATS {eval_result['ATS']:.1f}"
                + "".join(f" | {n} {m['SR']:.2f}" for n, m in val.items())
            )
            if tb:
                for k, v in eval_result.items():
                    tb.add_scalar(f"eval/{k}", v, step)
                for n, m in val.items():
                    tb.add_scalar(f"validation/{n}/SR", m["SR"], step)
        if step >= next_log or step >= tcfg.total_steps:
            wall = time.monotonic() - t_start
            sr = float(np.mean([h[0] for h in history])) if history else float("nan")
            ret = float(np.mean([h[1] for h in history])) if history else float("nan")
            terms_mean = terms_sum / max(1, tcfg.log_every)
            row = [
                step,
                f"{wall:.1f}",
                episodes,
                f"{sr:.4f}",
                f"{ret:.2f}",
                eval_result.get("SR", ""),
                eval_result.get("CR", ""),
                eval_result.get("return", ""),
                eval_result.get("ATS", ""),
                f"{agent.alpha:.5f}" if np.isfinite(agent.alpha) else "",
                metrics.get("loss/critic", ""),
                metrics.get("loss/actor", ""),
                f"{step / max(t_env, 1e-9):.0f}",
                f"{upd_done / max(t_upd, 1e-9):.1f}",
                *[f"{t:.4f}" for t in terms_mean],
            ]
            writer.writerow(row)
            csv_file.flush()
            if tb:
                tb.add_scalar("train/success_rate_100ep", sr, step)
                tb.add_scalar("train/return_100ep", ret, step)
                for k, v in metrics.items():
                    tb.add_scalar(k, v, step)
                for t, v in zip(REWARD_TERMS, terms_mean, strict=False):
                    tb.add_scalar(f"reward_terms/{t}", v, step)
            bar.set_postfix(sr=f"{sr:.2f}", ret=f"{ret:.0f}")
            terms_sum[:] = 0
            next_log += tcfg.log_every
            eval_result = {}
        if step >= next_ckpt:
            _save_checkpoint(
                ckpt_path,
                {
                    "learner": learner.state_dict(),
                    "step": step,
                    "episodes": episodes,
                    "history": list(history),
                    "rng": rng,
                    "torch_rng": torch.get_rng_state(),
                    "best_val_sr": best_val_sr,
                },
            )
            next_ckpt += tcfg.checkpoint_every
    bar.close()
    csv_file.close()
    env.close()
    torch.save(agent.actor.state_dict(), out / "actor.pt")
    final = evaluate(
        agent,
        features,
        tcfg.scenario,
        args.sensors,
        args.seed + EVAL_SEED_OFFSET,
        max(tcfg.eval_episodes, 100),
        tcfg.num_envs,
        tcfg.sim_config,
    )
    wall = time.monotonic() - t_start
    summary = {
        "algo": algo,
        "sensors": args.sensors,
        "seed": args.seed,
        "steps": step,
        "episodes": episodes,
        "updates": agent.updates,
        "wall_s": wall,
        "env_steps_per_s": step / max(t_env, 1e-9),
        "updates_per_s": upd_done / max(t_upd, 1e-9),
        "final_eval": final,
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    print(
        f"[train] done: {algo} {args.sensors} seed {args.seed}: {step} steps in {wall / 60:.1f} "
        f"min, eval success {final['SR']:.1%} (collision {final['CR']:.1%},"
        f" timeout {final['TR']:.1%}) over 100 held-out episodes; {out}"
    )
    if tb:
        tb.close()
    return summary


def build_parser() -> argparse.ArgumentParser:
    """The command line of ``uav-fusion-train``."""
    p = argparse.ArgumentParser(prog="uav-fusion-train", description=__doc__.split("\n")[0])
    p.add_argument(
        "--algo",
        choices=["sacp", "sac", "td3", "ddpg", "ppo"],
        default=None,
        help="algorithm (default: the config file's)",
    )
    p.add_argument(
        "--config",
        type=Path,
        default=None,
        help="hyper-parameter file (default: trainer/configs/ALGO.yaml)",
    )
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--steps", type=int, default=0, help="environment transitions (0: config's)")
    p.add_argument("--sensors", choices=["fusion", "depth", "lidar"], default="fusion")
    p.add_argument("--out", type=Path, required=True, help="run directory (logs, checkpoints)")
    p.add_argument("--encoder", type=Path, default=None, help="pre-trained encoder.pt to reuse")
    p.add_argument("--resume", action="store_true", help="continue from OUT/checkpoint.pkl")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    return p


def main(argv: list[str] | None = None) -> int:
    """Entry point."""
    args = build_parser().parse_args(argv)
    train(args)
    return 0


if __name__ == "__main__":
    sys.exit(main())
