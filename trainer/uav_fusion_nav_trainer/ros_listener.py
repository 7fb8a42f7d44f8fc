"""Helper process of the harness's ROS path: logs, per step, whether the safety filter changed the
command and how long the decision took, tagged with the sim's current episode index.

    python3 -m uav_fusion_nav_trainer.ros_listener OUT.jsonl   (namespace /uav)

One JSON line per message: ``{"episode": i, "modified": 0|1}`` per SafetyStatus (MODIFIED or
STOPPED count as an intervention) and ``{"episode": i, "ms": total}`` per DecisionStats.
Waits for the master, exits on shutdown.
"""

from __future__ import annotations

import sys


def main(argv: list[str] | None = None) -> int:
    """Entry point."""
    import rospy
    from uav_fusion_nav.msg import DecisionStats, EpisodeStatus, SafetyStatus

    out = open((argv or sys.argv[1:])[0], "w", buffering=1)  # noqa: SIM115 (lives until exit)
    state = {"episode": 0}
    ns = "/uav/"
    rospy.init_node("ufn_eval_listener", anonymous=True, disable_signals=False)

    def on_episode(msg: EpisodeStatus) -> None:
        state["episode"] = int(msg.episode_index)

    def on_safety(msg: SafetyStatus) -> None:
        hit = msg.action in (SafetyStatus.MODIFIED, SafetyStatus.STOPPED)
        out.write(f'{{"episode": {state["episode"]}, "modified": {int(hit)}}}\n')

    def on_stats(msg: DecisionStats) -> None:
        if not msg.stale:
            out.write(f'{{"episode": {state["episode"]}, "ms": {msg.total_ms:.4f}}}\n')

    rospy.Subscriber(ns + "episode", EpisodeStatus, on_episode, queue_size=100)
    rospy.Subscriber(ns + "safety_status", SafetyStatus, on_safety, queue_size=100)
    rospy.Subscriber(ns + "decision_stats", DecisionStats, on_stats, queue_size=100)
    rospy.spin()
    return 0


if __name__ == "__main__":
    sys.exit(main())
