"""Gymnasium registration of the simulator environment (imports neither the simulator nor ROS)."""

from __future__ import annotations

import gymnasium

ENV_ID = "UavFusionNav-v0"
ENTRY_POINT = "uav_fusion_nav_trainer.envs:UavFusionNavEnv"


def register_envs() -> None:
    """Registers ``UavFusionNav-v0`` with Gymnasium; calling it again does nothing.

    The entry point is a string, so the C++ simulator module is only imported when an environment
    is made (``gymnasium.make("UavFusionNav-v0", scenario="mission_1", sensors="depth")``).
    Episodes end through the simulator's own timeout (``truncated``), so no ``TimeLimit`` wrapper
    is added.
    """
    if ENV_ID in gymnasium.registry:
        return
    gymnasium.register(id=ENV_ID, entry_point=ENTRY_POINT, nondeterministic=False)
