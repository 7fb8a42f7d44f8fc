"""Helper process of the harness's ROS path: logs, per step, whether the safety filter changed the
command and how long the decision took, with the message's stamp (sim time).

    python3 -m uav_fusion_nav_trainer.ros_listener OUT.jsonl [READY_FILE]   (namespace /uav)

One JSON line per message: ``{"t": stamp_s, "modified": 0|1}`` per SafetyStatus (MODIFIED or
STOPPED count as an intervention) and ``{"t": stamp_s, "ms": total}`` per DecisionStats. The
harness assigns lines to episodes by stamp with the sim's episode log (``end_stamp_s``), so no
message is attributed by arrival order across topics. Writes READY_FILE once subscribed. Waits for
the master, exits on shutdown.
"""

from __future__ import annotations

import sys


def main(argv: list[str] | None = None) -> int:
    """Entry point."""
    import rospy
    from uav_fusion_nav.msg import DecisionStats, SafetyStatus

    args = argv or sys.argv[1:]
    out = open(args[0], "w", buffering=1)  # noqa: SIM115 (lives until exit)
    ns = "/uav/"
    rospy.init_node("ufn_eval_listener", anonymous=True, disable_signals=False)

    def on_safety(msg: SafetyStatus) -> None:
        hit = msg.action in (SafetyStatus.MODIFIED, SafetyStatus.STOPPED)
        out.write(f'{{"t": {msg.header.stamp.to_sec():.6f}, "modified": {int(hit)}}}\n')

    def on_stats(msg: DecisionStats) -> None:
        if not msg.stale:
            out.write(f'{{"t": {msg.header.stamp.to_sec():.6f}, "ms": {msg.total_ms:.4f}}}\n')

    rospy.Subscriber(ns + "safety_status", SafetyStatus, on_safety, queue_size=1000)
    rospy.Subscriber(ns + "decision_stats", DecisionStats, on_stats, queue_size=1000)
    if len(args) > 1:
        open(args[1], "w").close()  # subscribed (the master knows): the launch may start
    rospy.spin()
    return 0


if __name__ == "__main__":
    sys.exit(main())
