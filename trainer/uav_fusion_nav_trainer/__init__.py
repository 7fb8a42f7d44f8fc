"""uav_fusion_nav trainer: SAC-P and the paper's DRL baselines on the C++ simulator."""

from uav_fusion_nav_trainer.registration import ENV_ID, register_envs

__version__ = "0.1.0"
__all__ = ["ENV_ID", "register_envs", "torch_info"]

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
