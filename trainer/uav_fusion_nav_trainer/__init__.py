"""uav_fusion_nav trainer: SAC-P and the paper's DRL baselines on the C++ simulator."""

import os

# One BLAS/OpenMP thread for every entry point (train, eval, export, sweep workers), set here
# because a package's __init__ runs before any of its submodules imports torch or numpy: on
# 2 cores OpenMP and OpenBLAS threads fight, torch.set_num_threads(1) does not stop the pool of
# Debian's OpenBLAS (pthread build), and OpenBLAS reads its count only when it is loaded.
# setdefault: a count set before the import wins (bench/trainer_compute.py sets its own from
# --threads / --openblas-threads, and ASDT in the harness is a one-core figure either way).
# sweep.py restores the same count in a Ray worker, where Ray had set OMP_NUM_THREADS first.
THREAD_DEFAULTS = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}
for _name, _count in THREAD_DEFAULTS.items():
    os.environ.setdefault(_name, _count)

from uav_fusion_nav_trainer.registration import ENV_ID, register_envs  # noqa: E402

__version__ = "0.1.0"
__all__ = ["ENV_ID", "THREAD_DEFAULTS", "register_envs", "torch_info"]

# gymnasium.make("UavFusionNav-v0") works once the package is imported; the simulator itself is
# imported only when an environment is made (see uav_fusion_nav_trainer.envs).
register_envs()


def torch_info() -> dict:
    """Version and build facts of the torch in use (must be Debian's, to match libtorch-dev)."""
    import torch

    return {
        "version": torch.__version__,
        "path": torch.__file__,
        "cuda": torch.cuda.is_available(),
        "threads": torch.get_num_threads(),
    }
