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

This module holds the configs (:class:`TrainConfig`, :func:`load_config`), the observation
features, the periodic evaluation and the loop (:func:`train`); the learners are
:mod:`.learners`, the run directory's files :mod:`.runlog`.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import torch
import yaml
from tqdm import tqdm

from .encoder_pretrain import PretrainConfig, pretrain_encoder
from .envs import UavFusionNavVecEnv
from .evaluate import run_episodes
from .learners import (
    as_tensors,
    build_learner,
    check_warmup,
    make_warmup,
    replay_spec,
    uses_oracle_warmup,
)
from .networks import DepthEncoder, bin_offsets, lidar_free_travel
from .paths import default_sim_config
from .ppo import PPO, PPOConfig
from .runlog import RunLog, TrainStats
from .sac_p import SACP, SACPConfig
from .td3 import TD3, TD3Config

__all__ = ["TrainConfig", "evaluate", "load_config", "main", "merged_sim_config", "train"]

EVAL_SEED_OFFSET = 1_000_003  #: evaluation seed = training seed + this (disjoint episodes)
#: |action| from which an action component counts as at its bound (the actors' tanh saturated)
AT_BOUND = 0.999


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


def check_sensors(sensors: str, sim_cfg: dict) -> None:
    """Refuses a sensor set the observation cannot honour: the goal guide plans on the LiDAR
    returns, so a depth-only agent with the guide on would read LiDAR through its goal input
    (ValueError naming the setting; trainer/configs/sacp_depth.yaml is the depth-only config).
    ``sim_cfg``: the merged sim config, read by the C++ parser (its defaults, not a copy)."""
    import uav_fusion_nav_sim as sim

    if sensors == "depth" and sim.parse_sim_config(yaml.safe_dump(sim_cfg)).guide["enabled"]:
        raise ValueError(
            "--sensors depth with observation.guide.enabled: the goal guide plans on LiDAR "
            "returns; set train.sim_overrides.observation.guide.enabled false (as "
            "trainer/configs/sacp_depth.yaml does)"
        )


def merged_sim_config(tcfg: TrainConfig) -> dict:
    """The simulator config a run trains on: ``tcfg.sim_config`` (default config/sim.yaml) with
    ``tcfg.sim_overrides`` merged section by section."""
    sim_cfg = yaml.safe_load(Path(tcfg.sim_config or default_sim_config()).read_text())
    for section, values in (tcfg.sim_overrides or {}).items():
        sim_cfg.setdefault(section, {}).update(values)
    return sim_cfg


def sim_observation_layout(sim_config: str | Path) -> tuple[int, int, int]:
    """``(lidar_frames, lidar_size, state_size)`` of a sim config file, as the C++ parser reads
    it."""
    import uav_fusion_nav_sim as sim

    c = sim.load_sim_config(str(sim_config))
    return int(c.lidar_frames), int(c.lidar_size), int(c.state_size)


class FeatureObs:
    """Env observation -> the agent's observation (depth stack replaced by frozen CNN features;
    with a LiDAR clearance, the bins' free travel computed once here and cached in the replay
    buffer as ``lidar_free`` instead of in every forward pass of an update; per scan with
    ``lidar_frames`` > 1)."""

    def __init__(
        self,
        encoder: DepthEncoder | None,
        sensors: str,
        lidar_clearance: float = 0.0,
        lidar_frames: int = 1,
    ) -> None:
        """``encoder`` is None for LiDAR-only agents; ``lidar_frames``: scans in the LiDAR
        observation (the sim config's ``observation.lidar_frames``)."""
        self.sensors = sensors
        self.lidar_frames = lidar_frames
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
            k = self.lidar_frames
            tables = bin_offsets(lidar.shape[1] // k)
            out["lidar_free"] = lidar_free_travel(lidar, self.lidar_clearance, k, *tables).numpy()
        return out

    def final(self, fnext: dict[str, np.ndarray], info: dict[str, Any]) -> dict[str, np.ndarray]:
        """The features of the observations a batch step ended in: ``fnext`` (already
        computed) where an episode goes on, the finished episodes' last observations where it
        ended (``info["final_obs"]``; ``fnext`` holds the next episodes' first there)."""
        ffinal = {k: v.copy() for k, v in fnext.items()}
        done = info["done"]
        if done.any():
            final = {k: v[done] for k, v in info["final_obs"].items()}
            for k, v in self(final).items():
                ffinal[k][done] = v
        return ffinal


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
    """The deterministic policy on episodes ``0..episodes-1`` of ``(scenario, seed)``; besides
    :func:`run_episodes`'s metrics ``at_bounds``: the fraction of its decisions with every action
    component at its bound (|a| >= AT_BOUND), where a tanh actor's gradient vanishes."""
    decisions = at_bounds = 0

    def policy(obs: dict[str, np.ndarray]) -> np.ndarray:
        nonlocal decisions, at_bounds
        a = agent.act(as_tensors(features(obs)), deterministic=True)
        decisions += len(a)
        at_bounds += int(np.count_nonzero(np.all(np.abs(a) >= AT_BOUND, axis=1)))
        return a

    result = run_episodes(policy, scenario, seed, episodes, num_envs, sensors, sim_config)
    result["at_bounds"] = at_bounds / max(decisions, 1)
    return result


def periodic_evaluation(
    agent: SACP | TD3 | PPO, features: FeatureObs, tcfg: TrainConfig, sensors: str, seed: int
) -> tuple[dict[str, float], dict[str, dict[str, float]]]:
    """``eval_episodes`` of the training scenario and ``validation_episodes`` of each
    validation scenario, all on the evaluation seed (disjoint from training's episodes)."""

    def run(scenario: str, episodes: int) -> dict[str, float]:
        return evaluate(
            agent,
            features,
            scenario,
            sensors,
            seed + EVAL_SEED_OFFSET,
            episodes,
            tcfg.num_envs,
            tcfg.sim_config,
        )

    result = run(tcfg.scenario, tcfg.eval_episodes)
    return result, {name: run(name, tcfg.validation_episodes) for name in tcfg.validation or []}


def depth_encoder(
    sensors: str, enc_cfg: PretrainConfig, encoder: Path | None, out: Path, seed: int, quiet: bool
) -> DepthEncoder | None:
    """The run's frozen depth CNN (None for LiDAR-only): ``encoder`` (``--encoder``) or an
    earlier ``out/encoder.pt``, copied into ``out`` to keep the run self-contained; else
    pre-trained now (writing ``out/encoder.pt``)."""
    if sensors not in ("fusion", "depth"):
        return None
    enc_path = Path(encoder) if encoder else out / "encoder.pt"
    net = DepthEncoder()  # before the pre-training too: it draws from torch's generator
    if enc_path.exists():
        net.load_state_dict(torch.load(enc_path))
        print(f"[train] depth encoder: loaded {enc_path}")
        if enc_path.resolve() != (out / "encoder.pt").resolve():
            torch.save(net.state_dict(), out / "encoder.pt")
        return net
    net, m = pretrain_encoder(enc_cfg, seed, out, show_progress=not quiet)
    print(
        f"[train] depth encoder pre-trained: val MSE {m['val_mse']:.5f} "
        f"(mean predictor {m['val_mse_mean_predictor']:.5f}) in {m['total_s']:.0f} s"
    )
    return net


def train(args: argparse.Namespace) -> dict[str, Any]:
    """Runs one training job (see the module docstring); returns the final summary."""
    config = args.config or default_config(args.algo or "sacp")
    algo, agent_cfg, enc_cfg, tcfg = load_config(config, args.algo)
    if args.steps:
        tcfg.total_steps = args.steps
    check_warmup(tcfg, algo)
    sim_cfg = merged_sim_config(tcfg)
    check_sensors(args.sensors, sim_cfg)
    run = RunLog(args.out)
    torch.set_num_threads(1)  # OpenMP and OpenBLAS threads fight on 2 cores (ARCHITECTURE.md)
    torch.manual_seed(args.seed)
    rng = np.random.default_rng(args.seed)
    run.write_config(algo, args.sensors, args.seed, agent_cfg, enc_cfg, tcfg, config)
    # The simulator config this run trains on, overrides applied, kept with the run.
    tcfg.sim_config = run.write_sim_config(sim_cfg)
    encoder = depth_encoder(args.sensors, enc_cfg, args.encoder, run.out, args.seed, args.quiet)
    lidar_clearance = float(getattr(agent_cfg, "lidar_clearance", 0.0))
    # the observation's LiDAR history and track memory are the simulator's (sim_overrides:
    # observation.lidar_frames, observation.track_lags)
    lidar_frames, lidar_size, state_size = sim_observation_layout(tcfg.sim_config)
    features = FeatureObs(encoder, args.sensors, lidar_clearance, lidar_frames)
    spec = replay_spec(
        args.sensors,
        features.encoder is not None,
        features.lidar_clearance > 0,
        lidar_size,
        state_size,
    )
    agent, learner = build_learner(
        algo, agent_cfg, tcfg, args.sensors, spec, args.seed, lidar_frames
    )
    step, stats = 0, TrainStats()
    if args.resume and (ck := run.load_checkpoint(learner)) is not None:
        step, rng, stats = ck["step"], ck["rng"], TrainStats(ck["episodes"], ck["history"])
        print(f"[train] resumed from {run.checkpoint_path} at step {step}")

    env = UavFusionNavVecEnv(
        tcfg.num_envs,
        scenario=tcfg.scenario,
        config=tcfg.sim_config,
        sensors=args.sensors,
        seed=args.seed,
    )
    obs, _ = env.reset(seed=args.seed + 7919 * (step // max(1, tcfg.num_envs)))
    fobs = features(obs)
    oracle_warmup = uses_oracle_warmup(tcfg, algo)
    warmup = make_warmup(env, tcfg, algo, agent_cfg, step)
    run.open_logs()
    t_start = time.monotonic()
    eval_result: dict[str, float] = {}  # of an evaluation since the last progress row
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
            if tcfg.demo_envs:  # the first envs keep flying the noisy oracle
                actions[: tcfg.demo_envs] = warmup.act(rng, tcfg.demo_envs)
        next_obs, reward, terminated, truncated, info = env.step(actions)
        if warmup is not None and info["done"].any():
            warmup.replan(info["done"])
        fnext = features(next_obs)
        ffinal = features.final(fnext, info)
        learner.observe(fobs, actions, reward, fnext, ffinal, terminated, truncated)
        stats.record_step(info, tcfg.demo_envs)
        fobs = fnext
        step += tcfg.num_envs
        bar.update(tcfg.num_envs)
        t1 = time.monotonic()
        stats.t_env += t1 - t0
        n_upd, metrics = learner.learn(step, rng)
        if n_upd:
            stats.record_updates(n_upd, metrics, time.monotonic() - t1)
        last = step >= tcfg.total_steps
        if step >= next_eval or last:
            eval_result, validation = periodic_evaluation(
                agent, features, tcfg, args.sensors, args.seed
            )
            per_scenario = tcfg.validation_episodes if tcfg.validation else tcfg.eval_episodes
            run.log_eval(step, eval_result, validation, agent.actor, per_scenario)
            next_eval += tcfg.eval_every
        if step >= next_log or last:
            wall_s = time.monotonic() - t_start
            run.log_progress(step, wall_s, stats, eval_result, agent.alpha, tcfg.log_every)
            bar.set_postfix(sr=f"{stats.success_rate():.2f}", ret=f"{stats.mean_return():.0f}")
            stats.terms_sum[:] = 0
            next_log += tcfg.log_every
            eval_result = {}
        if step >= next_ckpt:
            run.save_checkpoint(learner, step, stats, rng)
            next_ckpt += tcfg.checkpoint_every
    bar.close()
    run.close_progress()
    env.close()
    return finish(run, agent, features, tcfg, algo, args, step, stats, t_start)


def finish(
    run: RunLog,
    agent: SACP | TD3 | PPO,
    features: FeatureObs,
    tcfg: TrainConfig,
    algo: str,
    args: argparse.Namespace,
    step: int,
    stats: TrainStats,
    t_start: float,
) -> dict[str, Any]:
    """``actor.pt``, the final evaluation (at least 100 held-out episodes), ``summary.json``
    and the ``[train] done`` line; returns the summary."""
    run.save_actor(agent.actor)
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
        "episodes": stats.episodes,
        "updates": agent.updates,
        "wall_s": wall,
        "env_steps_per_s": step / max(stats.t_env, 1e-9),
        "updates_per_s": stats.updates / max(stats.t_upd, 1e-9),
        "final_eval": final,
    }
    run.write_summary(summary)
    print(
        f"[train] done: {algo} {args.sensors} seed {args.seed}: {step} steps in {wall / 60:.1f} "
        f"min, eval success {final['SR']:.1%} (collision {final['CR']:.1%},"
        f" timeout {final['TR']:.1%}) over 100 held-out episodes; {run.out}"
    )
    run.close()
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
