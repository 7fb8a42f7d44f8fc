"""``uav-fusion-reference``: the trainer's algorithms against Stable-Baselines3 on a standard task.

The hand-written SAC (SAC-P's core, uniform replay), TD3, DDPG and PPO of this package train on a
Gymnasium task (default ``Pendulum-v1``) through the same learners, replay buffer and rollout the
UAV training uses (:func:`~.learners.build_learner` with ``sensors="state"``: the observation
vector is the network's state input), and SB3's implementation of the same algorithm trains on
the same task with the same budget and hyper-parameters. Both are scored the same way: the mean
return of the deterministic policy over ``--eval-episodes`` episodes with fixed seeds. A baseline
is credible when its final return lies within the seeds' SDs of SB3's.

What is the same on both sides (:data:`SETTINGS`): steps, learning rates, batch, buffer, discount,
target rate, warm-up steps, updates per step, exploration noise, PPO's rollout, epochs, minibatch
and clip; the networks have the same layer widths (ours: the state branch's 128 units, then the
MLP; SB3: ``net_arch = [128, *hidden]``). What differs, by design of ours: SB3's critics read
``[obs, action]`` at their first layer, ours append the action after the state branch (the
paper's critic); our PPO squashes its Gaussian with tanh (the exported action is ``tanh(mean)``
for every method) where SB3's clips an unsquashed one. Actions are normalised to [-1, 1] and
scaled to the task's bounds on our side; SB3 does the same internally.

``uav-fusion-reference --out docs/results/reference`` writes ``results.json`` and a Markdown
table ``reference.md``; about 2 minutes per run and seed on one core.
"""

from __future__ import annotations

import argparse
import json
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import torch

from .learners import as_tensors, build_learner
from .per import FieldSpec
from .ppo import PPOConfig
from .sac_p import SACPConfig
from .td3 import TD3Config

__all__ = ["SETTINGS", "evaluate_policy", "main", "train_ours", "train_sb3"]

ENV_ID = "Pendulum-v1"

_OFF_POLICY: dict[str, Any] = {"steps": 20_000, "num_envs": 1, "learning_starts": 100}
_OFF_POLICY_HP: dict[str, Any] = {
    "lr": 1e-3,
    "batch_size": 256,
    "gamma": 0.99,
    "tau": 0.005,
    "hidden": (256, 256),
}
#: per algorithm: steps, envs, warm-up steps (one update per env step after them), and the
#: hyper-parameters of both sides (rl-baselines3-zoo's Pendulum-v1 budgets, 2e4 off-policy and
#: 1e5 PPO steps, with its learning rate 1e-3; SB3's defaults otherwise)
SETTINGS: dict[str, dict[str, Any]] = {
    "sac": {**_OFF_POLICY, "hp": _OFF_POLICY_HP},
    "td3": {**_OFF_POLICY, "hp": {**_OFF_POLICY_HP, "explore_noise": 0.1}},
    "ddpg": {**_OFF_POLICY, "hp": {**_OFF_POLICY_HP, "explore_noise": 0.1}},
    "ppo": {
        "steps": 100_000,
        "num_envs": 4,
        "learning_starts": 0,
        "hp": {
            "lr": 1e-3,
            "gamma": 0.9,
            "gae_lambda": 0.95,
            "n_steps": 1024,
            "epochs": 10,
            "batch_size": 64,
            "clip_range": 0.2,
            "hidden": (64, 64),
        },
    },
}


def _agent_config(algo: str, hp: dict[str, Any], steps: int) -> Any:
    """Our hyper-parameter dataclass for ``algo`` from the shared settings (rewards unscaled,
    no gradient clipping off-policy: SB3 has none)."""
    if algo == "sac":
        return SACPConfig(
            gamma=hp["gamma"],
            tau=hp["tau"],
            actor_lr=hp["lr"],
            critic_lr=hp["lr"],
            alpha_lr=hp["lr"],
            init_alpha=1.0,  # SB3's ent_coef "auto": log alpha starts at 0
            batch_size=hp["batch_size"],
            buffer_size=steps,
            prioritized=False,
            reward_scale=1.0,
            hidden=hp["hidden"],
            grad_clip=0.0,
        )
    if algo in ("td3", "ddpg"):
        ddpg = algo == "ddpg"
        return TD3Config(
            gamma=hp["gamma"],
            tau=hp["tau"],
            actor_lr=hp["lr"],
            critic_lr=hp["lr"],
            batch_size=hp["batch_size"],
            buffer_size=steps,
            reward_scale=1.0,
            hidden=hp["hidden"],
            grad_clip=0.0,
            twin=not ddpg,
            policy_delay=1 if ddpg else 2,
            target_noise=0.0 if ddpg else 0.2,
            explore_noise=hp["explore_noise"],
        )
    return PPOConfig(
        gamma=hp["gamma"],
        gae_lambda=hp["gae_lambda"],
        lr=hp["lr"],
        n_steps=hp["n_steps"],
        epochs=hp["epochs"],
        minibatch_size=hp["batch_size"],
        clip_range=hp["clip_range"],
        reward_scale=1.0,
        hidden=hp["hidden"],
    )


def evaluate_policy(
    act: Callable[[np.ndarray], np.ndarray], env_id: str = ENV_ID, episodes: int = 10
) -> list[float]:
    """Returns of the deterministic policy ``act`` (observation -> action in the task's units)
    on episodes seeded 10_000 + i: the same episodes for every method."""
    import gymnasium as gym

    env = gym.make(env_id)
    returns = []
    for i in range(episodes):
        obs, _ = env.reset(seed=10_000 + i)
        total, done = 0.0, False
        while not done:
            obs, r, terminated, truncated, _ = env.step(act(obs))
            total += float(r)
            done = terminated or truncated
        returns.append(total)
    env.close()
    return returns


def train_ours(
    algo: str, seed: int, steps: int | None = None, env_id: str = ENV_ID, progress: bool = False
) -> tuple[Callable[[np.ndarray], np.ndarray], dict[str, Any]]:
    """Trains this package's ``algo`` on ``env_id`` (``steps``: the settings' budget unless
    given); returns (deterministic policy in the task's units, run info)."""
    import gymnasium as gym
    from tqdm import tqdm

    from .train import TrainConfig

    s = SETTINGS[algo]
    steps = int(steps or s["steps"])
    n = s["num_envs"]
    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    envs = [gym.make(env_id) for _ in range(n)]
    low, high = envs[0].action_space.low, envs[0].action_space.high
    obs_dim, action_dim = envs[0].observation_space.shape[0], envs[0].action_space.shape[0]
    tcfg = TrainConfig(
        num_envs=n, total_steps=steps, learning_starts=s["learning_starts"], updates_per_step=1.0
    )
    spec = {"state": FieldSpec((obs_dim,), np.float32)}
    agent, learner = build_learner(
        algo, _agent_config(algo, s["hp"], steps), tcfg, "state", spec, seed, action_dim=action_dim
    )

    def to_env(a: np.ndarray) -> np.ndarray:
        return low + (np.asarray(a, np.float64) + 1.0) * 0.5 * (high - low)

    obs = np.stack([e.reset(seed=seed * 1000 + i)[0] for i, e in enumerate(envs)])
    obs = obs.astype(np.float32)
    step, t0 = 0, time.monotonic()
    bar = tqdm(total=steps, desc=f"ours {algo} s{seed}", disable=not progress, leave=False)
    while step < steps:
        actions = learner.act({"state": obs}, step, rng)
        nxt, final = np.empty_like(obs), np.empty_like(obs)
        reward, term, trunc = np.empty(n, np.float32), np.empty(n, bool), np.empty(n, bool)
        for i, e in enumerate(envs):
            o, reward[i], term[i], trunc[i], _ = e.step(to_env(actions[i]))
            final[i] = o
            nxt[i] = e.reset()[0] if term[i] or trunc[i] else o
        learner.observe(
            {"state": obs}, actions, reward, {"state": nxt}, {"state": final}, term, trunc
        )
        obs = nxt
        step += n
        bar.update(n)
        learner.learn(step, rng)
    bar.close()
    for e in envs:
        e.close()

    def policy(o: np.ndarray) -> np.ndarray:
        batch = as_tensors({"state": np.asarray(o, np.float32)[None]})
        return to_env(agent.act(batch, deterministic=True)[0])

    return policy, {"steps": step, "train_s": time.monotonic() - t0}


def train_sb3(
    algo: str, seed: int, steps: int | None = None, env_id: str = ENV_ID, progress: bool = False
) -> tuple[Callable[[np.ndarray], np.ndarray], dict[str, Any]]:
    """Trains Stable-Baselines3's ``algo`` on ``env_id`` with the same settings; returns
    (deterministic policy in the task's units, run info)."""
    import gymnasium as gym
    import stable_baselines3 as sb3
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.noise import NormalActionNoise

    s, hp = SETTINGS[algo], SETTINGS[algo]["hp"]
    steps = int(steps or s["steps"])
    arch = [128, *hp["hidden"]]  # our state branch's 128 units, then the MLP
    common = {"gamma": hp["gamma"], "learning_rate": hp["lr"], "seed": seed, "device": "cpu"}
    if algo == "ppo":
        env = make_vec_env(env_id, n_envs=s["num_envs"], seed=seed)
        model = sb3.PPO(
            "MlpPolicy",
            env,
            n_steps=hp["n_steps"],
            batch_size=hp["batch_size"],
            n_epochs=hp["epochs"],
            gae_lambda=hp["gae_lambda"],
            clip_range=hp["clip_range"],
            ent_coef=0.0,
            policy_kwargs={"net_arch": {"pi": arch, "vf": arch}},
            **common,
        )
    else:
        env = gym.make(env_id)
        kw = {
            "buffer_size": steps,
            "learning_starts": s["learning_starts"],
            "batch_size": hp["batch_size"],
            "tau": hp["tau"],
            "train_freq": 1,
            "gradient_steps": 1,
            "policy_kwargs": {"net_arch": arch},
            **common,
        }
        if algo == "sac":
            model = sb3.SAC("MlpPolicy", env, **kw)
        else:
            dim = env.action_space.shape[0]
            # SB3's noise is in the task's units (Pendulum: +-2); ours in normalised [-1, 1]
            sigma = hp["explore_noise"] * 0.5 * (env.action_space.high - env.action_space.low)
            kw["action_noise"] = NormalActionNoise(np.zeros(dim), sigma * np.ones(dim))
            model = (sb3.DDPG if algo == "ddpg" else sb3.TD3)("MlpPolicy", env, **kw)
    torch.manual_seed(seed)
    t0 = time.monotonic()
    model.learn(
        total_timesteps=steps, callback=_tqdm_callback(f"sb3 {algo} s{seed}", steps, progress)
    )
    train_s = time.monotonic() - t0

    def policy(o: np.ndarray) -> np.ndarray:
        return model.predict(o, deterministic=True)[0]

    return policy, {"steps": int(model.num_timesteps), "train_s": train_s}


def _tqdm_callback(desc: str, total: int, enabled: bool) -> Any:
    """An SB3 callback showing tqdm's progress bar, like the trainer's (SB3's own needs
    ``rich``); made here so that SB3 is imported only when it runs."""
    from stable_baselines3.common.callbacks import BaseCallback
    from tqdm import tqdm

    class TqdmCallback(BaseCallback):
        def __init__(self) -> None:
            super().__init__()
            self.bar = tqdm(total=total, desc=desc, disable=not enabled, leave=False)

        def _on_step(self) -> bool:
            self.bar.update(self.model.num_timesteps - self.bar.n)
            return True

        def _on_training_end(self) -> None:
            self.bar.close()

    return TqdmCallback()


def _table(results: list[dict[str, Any]]) -> str:
    """Markdown: per algorithm, ours and SB3's final return (mean +- SD over seeds)."""
    lines = [
        "| algorithm | steps | ours: return (mean +- SD) | SB3: return (mean +- SD) | "
        "difference in SB3 SDs | seeds |",
        "|---|---|---|---|---|---|",
    ]
    for algo in SETTINGS:
        rows = {
            impl: [r for r in results if r["algo"] == algo and r["impl"] == impl]
            for impl in ("ours", "sb3")
        }
        if not rows["ours"] or not rows["sb3"]:
            continue
        ours = np.array([r["return_mean"] for r in rows["ours"]])
        ref = np.array([r["return_mean"] for r in rows["sb3"]])
        sd = ref.std(ddof=1) if len(ref) > 1 else float("nan")
        gap = (ours.mean() - ref.mean()) / sd if sd > 0 else float("nan")
        lines.append(
            f"| {algo} | {rows['ours'][0]['steps']:,} | {ours.mean():.1f} +- "
            f"{ours.std(ddof=1) if len(ours) > 1 else 0:.1f} | {ref.mean():.1f} +- {sd:.1f} | "
            f"{gap:+.2f} | {len(ours)} / {len(ref)} |"
        )
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    """CLI: every (algorithm, implementation, seed) in turn, results appended as they finish
    (a rerun skips what ``results.json`` already holds)."""
    p = argparse.ArgumentParser(prog="uav-fusion-reference", description=__doc__.split("\n")[0])
    p.add_argument("--algos", nargs="+", default=list(SETTINGS), choices=list(SETTINGS))
    p.add_argument("--impls", nargs="+", default=["ours", "sb3"], choices=["ours", "sb3"])
    p.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2])
    p.add_argument("--steps", type=int, default=None, help="override every budget (smoke runs)")
    p.add_argument("--env", default=ENV_ID)
    p.add_argument("--eval-episodes", type=int, default=10)
    p.add_argument("--out", type=Path, required=True)
    args = p.parse_args(argv)
    torch.set_num_threads(1)
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / "results.json"
    results: list[dict[str, Any]] = json.loads(path.read_text()) if path.exists() else []
    done = {(r["algo"], r["impl"], r["seed"], r["env"]) for r in results}
    trainers = {"ours": train_ours, "sb3": train_sb3}
    for algo in args.algos:
        for seed in args.seeds:
            for impl in args.impls:
                if (algo, impl, seed, args.env) in done:
                    continue
                policy, info = trainers[impl](algo, seed, args.steps, args.env, progress=True)
                rets = evaluate_policy(policy, args.env, args.eval_episodes)
                row = {"algo": algo, "impl": impl, "seed": seed, "env": args.env, **info}
                row.update(return_mean=float(np.mean(rets)), returns=rets)
                results.append(row)
                path.write_text(json.dumps(results, indent=1))
                print(
                    f"{algo:5s} {impl:4s} seed {seed}: return {row['return_mean']:8.1f} "
                    f"({info['train_s']:.0f} s)",
                    flush=True,
                )
    table = _table([r for r in results if r["env"] == args.env])
    (args.out / "reference.md").write_text(
        f"# {args.env}: the trainer's algorithms against Stable-Baselines3\n\n"
        f"`uav-fusion-reference --out {args.out}` (deterministic return over "
        f"{args.eval_episodes} fixed episodes at the end of training)\n\n{table}"
    )
    print(table)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
