#!/usr/bin/python3
"""rostest: a classical planner nodelet flies the lockstep sim to the goal (easy scenario)."""

import math
import threading
import unittest

import rospy
import rostest
from uav_fusion_nav.msg import DecisionStats, EpisodeStatus


class PlannerToGoalTest(unittest.TestCase):
    def test_reaches_the_goal_with_finite_commands_within_limits(self):
        expected = rospy.get_param("expected_planner")
        ended, stats = [], []
        cv = threading.Condition()

        def on_episode(msg):
            with cv:
                if msg.outcome != EpisodeStatus.RUNNING:
                    ended.append(msg)
                cv.notify_all()

        def on_stats(msg):
            with cv:
                stats.append(msg)

        rospy.Subscriber("episode", EpisodeStatus, on_episode)
        rospy.Subscriber("decision_stats", DecisionStats, on_stats)
        with cv:
            self.assertTrue(cv.wait_for(lambda: len(ended) >= 3, timeout=90), "< 3 episodes ended")
            got = list(stats)
        outcomes = [e.outcome for e in ended[:3]]
        self.assertEqual(outcomes, [EpisodeStatus.SUCCESS] * 3, f"outcomes {outcomes}")
        # a loaded machine can let the watchdog fire between episodes (a zero command, stale=True)
        decisions = [s for s in got if not s.stale]
        self.assertGreater(len(decisions), 20)
        self.assertLess(len(got) - len(decisions), 0.1 * len(got))
        self.assertEqual({s.planner for s in got}, {expected})
        for s in got:
            v, w = s.command.linear.x, s.command.angular.z
            self.assertTrue(math.isfinite(v) and math.isfinite(w))
            self.assertLessEqual(abs(v), 1.0 + 1e-6)
            self.assertLessEqual(abs(w), 1.0 + 1e-6)


if __name__ == "__main__":
    rospy.init_node("test_planner_nodelet")
    rostest.rosrun("uav_fusion_nav", "planner_to_goal", PlannerToGoalTest)
