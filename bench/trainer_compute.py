#!/usr/bin/env python3
"""Benchmark (not a test): what the trainer's networks and replay cost on this CPU.

Measures, with ``torch.set_num_threads(THREADS)`` (1 by default, as the learner runs):

1. the paper's CNN (:class:`DepthEncoder`) forward at batch 1 and 256: eager (``no_grad``),
   ``torch.jit.freeze(torch.jit.script(...))``, and frozen + ``torch.jit.optimize_for_inference``;
2. one SAC-P update (twin-Q critic loss with IS weights, actor loss, temperature loss, three Adam
   steps, EMA of the target critic) on depth *features* (frozen CNN, features in the replay
   buffer), at batch 256 / 128 / 64; the forward+backward part alone is timed too;
3. prioritized replay ``sample`` + ``update_priorities`` at batch 256;
4. optionally (``--with-cnn``) the same update with the CNN inside actor and critic (end to end).

``OPENBLAS_NUM_THREADS`` is set to the same count before torch loads: Debian's torch does its
matmuls in OpenBLAS (pthread build), whose own pool ignores ``torch.set_num_threads``.
Prints a table and the command that reproduces it::

    .venv/bin/python bench/trainer_compute.py [--threads 1] [--openblas-threads N] [--with-cnn]
"""

import argparse
import copy
import os
import platform
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path


def _parse_args() -> argparse.Namespace:
    ap = argparse.ArgumentParser(description="What the trainer's networks and replay cost.")
    ap.add_argument("--threads", type=int, default=1, help="torch.set_num_threads")
    ap.add_argument(
        "--openblas-threads",
        type=int,
        default=None,
        help="OPENBLAS_NUM_THREADS (default: same as --threads); torch.set_num_threads does not "
        "limit the OpenBLAS pool that Debian's torch uses for matmul",
    )
    ap.add_argument("--with-cnn", action="store_true", help="also time an end-to-end update")
    return ap.parse_args()


# OpenBLAS reads its thread count when it is loaded, i.e. at `import torch`: set it first.
ARGS = _parse_args() if __name__ == "__main__" else None
if ARGS is not None:
    blas = ARGS.openblas_threads if ARGS.openblas_threads is not None else ARGS.threads
    os.environ["OPENBLAS_NUM_THREADS"] = str(blas)

import numpy as np  # noqa: E402
import torch  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "trainer"))

from uav_fusion_nav_trainer.networks import (  # noqa: E402
    Actor,
    Critic,
    DepthEncoder,
    ExportableDepthEncoder,
)
from uav_fusion_nav_trainer.per import PrioritizedReplayBuffer, default_obs_spec  # noqa: E402


def timeit(fn: Callable[[], object], reps: int, warmup: int) -> tuple[float, float, float]:
    """(p50 wall, mean wall, p50 process CPU) time of ``fn`` in milliseconds.

    The CPU time is less disturbed than wall time when other processes share the cores.
    """
    for _ in range(warmup):
        fn()
    wall, cpu = [], []
    for _ in range(reps):
        c0, t0 = time.process_time(), time.perf_counter()
        fn()
        wall.append((time.perf_counter() - t0) * 1e3)
        cpu.append((time.process_time() - c0) * 1e3)
    return statistics.median(wall), statistics.fmean(wall), statistics.median(cpu)


def make_obs(batch: int, depth_features: bool) -> dict[str, torch.Tensor]:
    obs = {"lidar": torch.rand(batch, 128), "state": torch.rand(batch, 5)}
    if depth_features:
        obs["depth_features"] = torch.rand(batch, 128)
    else:
        obs["depth"] = torch.rand(batch, 4, 64, 64)
    return obs


class SacUpdate:
    """One SAC-P gradient step, as sac_p.py will do it (kept here only to time it)."""

    def __init__(self, depth_features: bool, gamma: float = 0.99, tau: float = 0.005) -> None:
        self.actor = Actor("fusion", depth_features)
        self.critic = Critic("fusion", depth_features)
        self.critic_target = copy.deepcopy(self.critic).requires_grad_(False)
        self.log_alpha = torch.zeros(1, requires_grad=True)
        self.actor_opt = torch.optim.Adam(self.actor.parameters(), lr=3e-4)
        self.critic_opt = torch.optim.Adam(self.critic.parameters(), lr=3e-4)
        self.alpha_opt = torch.optim.Adam([self.log_alpha], lr=3e-4)
        self.gamma, self.tau, self.target_entropy = gamma, tau, -2.0
        self.depth_features = depth_features

    def batch(self, n: int) -> dict:
        return {
            "obs": make_obs(n, self.depth_features),
            "next_obs": make_obs(n, self.depth_features),
            "action": torch.rand(n, 2) * 2 - 1,
            "reward": torch.randn(n),
            "done": torch.zeros(n),
            "weights": torch.rand(n),
        }

    def critic_loss(self, b: dict) -> tuple[torch.Tensor, torch.Tensor]:
        alpha = self.log_alpha.exp().detach()
        with torch.no_grad():
            next_a, next_logp, _ = self.actor(b["next_obs"])
            tq1, tq2 = self.critic_target(b["next_obs"], next_a)
            target = b["reward"] + self.gamma * (1 - b["done"]) * (
                torch.min(tq1, tq2) - alpha * next_logp
            )
        q1, q2 = self.critic(b["obs"], b["action"])
        td = q1 - target
        return (b["weights"] * (td.pow(2) + (q2 - target).pow(2))).mean(), td.detach()

    def actor_alpha_loss(self, b: dict) -> tuple[torch.Tensor, torch.Tensor]:
        alpha = self.log_alpha.exp().detach()
        a, logp, _ = self.actor(b["obs"])
        q1p, q2p = self.critic(b["obs"], a)
        actor_loss = (alpha * logp - torch.min(q1p, q2p)).mean()
        alpha_loss = -(self.log_alpha * (logp.detach() + self.target_entropy)).mean()
        return actor_loss, alpha_loss

    def forward_backward(self, b: dict) -> None:
        critic_loss, _ = self.critic_loss(b)
        actor_loss, alpha_loss = self.actor_alpha_loss(b)
        (critic_loss + actor_loss + alpha_loss).backward()
        for p in [*self.actor.parameters(), *self.critic.parameters(), self.log_alpha]:
            p.grad = None

    def step(self, b: dict) -> torch.Tensor:
        critic_loss, td = self.critic_loss(b)
        self.critic_opt.zero_grad(set_to_none=True)
        critic_loss.backward()
        self.critic_opt.step()
        actor_loss, alpha_loss = self.actor_alpha_loss(b)  # through the updated critic
        self.actor_opt.zero_grad(set_to_none=True)
        self.alpha_opt.zero_grad(set_to_none=True)
        (actor_loss + alpha_loss).backward()
        self.actor_opt.step()
        self.alpha_opt.step()
        with torch.no_grad():
            for p, tp in zip(
                self.critic.parameters(), self.critic_target.parameters(), strict=True
            ):
                tp.lerp_(p, self.tau)
        return td


def main() -> None:
    args = ARGS if ARGS is not None else _parse_args()
    torch.set_num_threads(args.threads)
    load0 = f"{os.getloadavg()[0]:.2f}"
    torch.manual_seed(0)
    rows: list[tuple[str, float, float, float]] = []

    # 1. CNN forward
    enc = ExportableDepthEncoder(DepthEncoder()).eval()
    frozen = torch.jit.freeze(torch.jit.script(copy.deepcopy(enc)))
    optimized = torch.jit.optimize_for_inference(torch.jit.freeze(torch.jit.script(enc)))
    for batch, reps, warm in ((1, 300, 30), (256, 12, 3)):
        x = torch.rand(batch, 4, 64, 64)
        for name, m in (
            ("eager", enc),
            ("script+freeze", frozen),
            ("+optimize_for_inf", optimized),
        ):
            with torch.no_grad():
                p50, mean, cpu = timeit(lambda m=m, x=x: m(x), reps, warm)
            rows.append((f"CNN forward  batch {batch:3d}  {name}", p50, mean, cpu))

    # 2. SAC-P update on depth features
    for batch in (256, 128, 64):
        upd = SacUpdate(depth_features=True)
        b = upd.batch(batch)
        p50, mean, cpu = timeit(lambda u=upd, b=b: u.forward_backward(b), 20, 3)
        rows.append((f"SAC fwd+bwd (features)  batch {batch:3d}", p50, mean, cpu))
        p50, mean, cpu = timeit(lambda u=upd, b=b: u.step(b), 20, 3)
        rows.append((f"SAC full update (features)  batch {batch:3d}", p50, mean, cpu))

    # 3. replay: 100k transitions of depth features; 20k of uint8 depth stacks
    rng = np.random.default_rng(0)
    for depth_features, cap in ((True, 100_000), (False, 20_000)):
        buf = PrioritizedReplayBuffer(cap, default_obs_spec(depth_features), seed=0)
        chunk = 1000
        obs = {k: rng.random((chunk, *s.shape), dtype=np.float32) for k, s in buf.obs_spec.items()}
        for _ in range(cap // chunk):
            buf.add(obs, np.zeros((chunk, 2)), np.zeros(chunk), obs, np.zeros(chunk))

        def sample_update(buf=buf) -> None:
            _, idx, _ = buf.sample(256, beta=0.5)
            buf.update_priorities(idx, rng.random(256))

        p50, mean, cpu = timeit(sample_update, 50, 5)
        what = "features" if depth_features else "uint8 depth"
        rows.append((f"PER sample+update 256 ({what}, N={cap:,})", p50, mean, cpu))

    # 4. end to end (CNN in actor and critic)
    if args.with_cnn:
        for batch in (64,):
            upd = SacUpdate(depth_features=False)
            b = upd.batch(batch)
            p50, mean, cpu = timeit(lambda u=upd, b=b: u.step(b), 5, 1)
            rows.append((f"SAC full update (end-to-end CNN)  batch {batch:3d}", p50, mean, cpu))

    print(f"torch {torch.__version__}, {torch.get_num_threads()} thread(s), {platform.processor()}")
    print(f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')}")
    print(f"load average before: {load0}, after: {os.getloadavg()[0]:.2f}")
    print(f"{'what':52s} {'p50 ms':>9s} {'mean ms':>9s} {'p50 CPU':>9s}")
    for name, p50, mean, cpu in rows:
        print(f"{name:52s} {p50:9.2f} {mean:9.2f} {cpu:9.2f}")
    cmd = f".venv/bin/python bench/trainer_compute.py --threads {args.threads}"
    if args.openblas_threads is not None:
        cmd += f" --openblas-threads {args.openblas_threads}"
    print("reproduce: " + cmd + (" --with-cnn" if args.with_cnn else ""))


if __name__ == "__main__":
    main()
