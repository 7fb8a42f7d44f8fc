#!/usr/bin/python3
"""rostest: sim_navigation.launch runs whole episodes through the safety filter."""

import math
import threading
import unittest

import rospy
import rostest
from uav_fusion_nav.msg import EpisodeStatus, SafetyStatus


class SimNavigationSmokeTest(unittest.TestCase):
    def test_episodes_complete_and_every_command_is_checked(self):
        done, safety = [], []
        cv = threading.Condition()

        def on_episode(msg):
            with cv:
                if msg.outcome != EpisodeStatus.RUNNING:
                    done.append(msg)
                cv.notify_all()

        def on_safety(msg):
            with cv:
                safety.append(msg)

        rospy.Subscriber("episode", EpisodeStatus, on_episode)
        rospy.Subscriber("safety_status", SafetyStatus, on_safety)
        with cv:
            self.assertTrue(
                cv.wait_for(lambda: len(done) >= 3, timeout=90),
                "fewer than 3 episodes ended",
            )
            checked = list(safety)
        self.assertGreater(len(checked), 10)
        actions = {s.action for s in checked}
        self.assertTrue(
            actions
            & {SafetyStatus.PASSED, SafetyStatus.MODIFIED, SafetyStatus.STOPPED},
            f"no command was checked against the map: {actions}",
        )
        self.assertNotIn(SafetyStatus.BYPASS, actions)
        for s in checked:
            self.assertTrue(
                math.isfinite(s.applied.linear.x) and math.isfinite(s.applied.angular.z)
            )
            self.assertLessEqual(abs(s.applied.linear.x), 1.0 + 1e-6)
        for e in done[:3]:
            self.assertGreater(e.step, 0)


if __name__ == "__main__":
    rospy.init_node("test_sim_navigation")
    rostest.rosrun("uav_fusion_nav", "sim_navigation_smoke", SimNavigationSmokeTest)
