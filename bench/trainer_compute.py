#!/usr/bin/env python3
"""Benchmark (not a test): what the trainer's networks and replay cost on this CPU.

Measures, with ``torch.set_num_threads(THREADS)`` (1 by default, as the learner runs):

1. the paper's CNN (:class:`DepthEncoder`) forward at batch 1 and 256: eager (``no_grad``),
   ``torch.jit.freeze(torch.jit.script(...))``, and frozen + ``torch.jit.optimize_for_inference``;
2. one update of the trainer's own SAC-P (:meth:`SACP.update
   <uav_fusion_nav_trainer.sac_p.SACP.update>`, the paper's SAC-P config: twin-Q critic loss with
   IS weights, actor loss, temperature loss, three Adam steps with gradient clipping, EMA of the
   target critic) on a real batch sampled from a :class:`PrioritizedReplayBuffer` of depth
   *features* (frozen CNN, features in the replay buffer), at batch 256 / 128 / 64; and the
   learner's whole step (sample, update, ``update_priorities``, as ``OffPolicyLearner.learn``);
3. prioritized replay ``sample`` + ``update_priorities`` at batch 256;
4. optionally (``--with-cnn``) the same update with the CNN inside actor and critic (end to end,
   uint8 depth stacks in the buffer).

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

from uav_fusion_nav_trainer.networks import DepthEncoder, ExportableDepthEncoder  # noqa: E402
from uav_fusion_nav_trainer.per import PrioritizedReplayBuffer, default_obs_spec  # noqa: E402
from uav_fusion_nav_trainer.sac_p import SACP, SACPConfig  # noqa: E402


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


def filled_buffer(
    depth_features: bool, capacity: int, rng: np.random.Generator
) -> PrioritizedReplayBuffer:
    """A full SAC-P replay buffer of random transitions (uniform observations in [0, 1), actions
    in [-1, 1], normal rewards, 1 % terminal)."""
    buf = PrioritizedReplayBuffer(capacity, default_obs_spec(depth_features), seed=0)
    chunk = min(1000, capacity)
    for _ in range(capacity // chunk):
        obs = {k: rng.random((chunk, *f.shape)) for k, f in buf.obs_spec.items()}
        nxt = {k: rng.random((chunk, *f.shape)) for k, f in buf.obs_spec.items()}
        action = rng.uniform(-1, 1, (chunk, 2))
        buf.add(obs, action, rng.standard_normal(chunk), nxt, rng.random(chunk) < 0.01)
    return buf


def sacp_rows(
    depth_features: bool, batches: tuple[int, ...], capacity: int, reps: int, what: str
) -> list[tuple[str, float, float, float]]:
    """Timings of ``SACP.update`` on one sampled batch, and of the learner's step (sample,
    update, priorities), per batch size."""
    rng = np.random.default_rng(0)
    buf = filled_buffer(depth_features, capacity, rng)
    rows = []
    for batch in batches:
        agent = SACP(SACPConfig(batch_size=batch), "fusion", depth_features=depth_features)
        b, _, w = buf.sample(batch, beta=0.4)
        p50, mean, cpu = timeit(lambda a=agent, b=b, w=w: a.update(b, w), reps, max(1, reps // 6))
        rows.append((f"SAC-P update ({what})  batch {batch:3d}", p50, mean, cpu))

        def learner_step(a: SACP = agent, n: int = batch) -> None:
            b, idx, w = buf.sample(n, beta=0.4)
            td, _ = a.update(b, w)
            buf.update_priorities(idx, td)

        if depth_features:
            p50, mean, cpu = timeit(learner_step, reps, max(1, reps // 6))
            rows.append((f"SAC-P sample+update+priorities  batch {batch:3d}", p50, mean, cpu))
    return rows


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

    # 2. the trainer's SAC-P update on depth features, batches from its replay buffer
    rows += sacp_rows(True, (256, 128, 64), 10_000, 20, "features")

    # 3. replay: 100k transitions of depth features; 20k of uint8 depth stacks
    rng = np.random.default_rng(0)
    for depth_features, cap in ((True, 100_000), (False, 20_000)):
        buf = filled_buffer(depth_features, cap, rng)

        def sample_update(buf=buf) -> None:
            _, idx, _ = buf.sample(256, beta=0.5)
            buf.update_priorities(idx, rng.random(256))

        p50, mean, cpu = timeit(sample_update, 50, 5)
        what = "features" if depth_features else "uint8 depth"
        rows.append((f"PER sample+update 256 ({what}, N={cap:,})", p50, mean, cpu))

    # 4. end to end (CNN in actor and critic, uint8 depth stacks in the buffer)
    if args.with_cnn:
        rows += sacp_rows(False, (64,), 2_000, 5, "end-to-end CNN")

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
