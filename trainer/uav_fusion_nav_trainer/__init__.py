"""uav_fusion_nav trainer: SAC-P and the paper's DRL baselines on the C++ simulator."""

__version__ = "0.1.0"


def torch_info() -> dict:
    """Version and build facts of the torch in use (must be Debian's, to match libtorch-dev)."""
    import torch

    return {
        "version": torch.__version__,
        "path": torch.__file__,
        "cuda": torch.cuda.is_available(),
        "threads": torch.get_num_threads(),
    }
