#!/usr/bin/python3
"""rostest: sim_navigation.launch runs whole episodes through the safety filter, each decision
checked, each episode ending in a real outcome and logged as it ended. (That the launch shuts down
after `episodes` is tested by trainer/tests/test_harness.py, whose ROS path waits for it.)"""

import json
import math
import os
import threading
import time
import unittest

import rosgraph
import rospkg
import rospy
import rostest
import yaml
from uav_fusion_nav.msg import EpisodeStatus, SafetyStatus

ENDED = {
    EpisodeStatus.SUCCESS: "success",
    EpisodeStatus.COLLISION: "collision",
    EpisodeStatus.OUT_OF_BOUNDS: "out_of_bounds",
    EpisodeStatus.TIMEOUT: "timeout",
}


class SimNavigationSmokeTest(unittest.TestCase):
    def test_episodes_complete_and_every_command_is_checked(self):
        done, safety = [], []
        cv = threading.Condition()

        def on_episode(msg):
            with cv:  # the lockstep republish may repeat a terminal status: keep the first
                if msg.outcome != EpisodeStatus.RUNNING and all(
                    d.episode_index != msg.episode_index for d in done
                ):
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
            actions & {SafetyStatus.PASSED, SafetyStatus.MODIFIED, SafetyStatus.STOPPED},
            f"no command was checked against the map: {actions}",
        )
        self.assertNotIn(SafetyStatus.BYPASS, actions)
        for s in checked:
            self.assertTrue(
                math.isfinite(s.applied.linear.x) and math.isfinite(s.applied.angular.z)
            )
            self.assertLessEqual(abs(s.applied.linear.x), 1.0 + 1e-6)
        cfg = os.path.join(rospkg.RosPack().get_path("uav_fusion_nav"), "config", "sim.yaml")
        with open(cfg) as f:
            t_max = yaml.safe_load(f)["episode"]["max_decisions"]
        first = done[:3]
        # Consecutive episodes, each with a real outcome that agrees with its length.
        self.assertEqual([e.episode_index for e in first], list(range(3)))
        for e in first:
            self.assertIn(e.outcome, ENDED)
            self.assertGreater(e.step, 0)
            if e.outcome == EpisodeStatus.TIMEOUT:
                self.assertEqual(e.step, t_max)
            else:
                self.assertLess(e.step, t_max)
        # Every decision of those episodes went through the filter (statuses of the episodes
        # before the 4th began; a few may precede this node's subscription).
        end = first[-1].header.stamp
        in_time = [s for s in checked if s.header.stamp <= end]
        self.assertGreaterEqual(len(in_time), sum(e.step for e in first) - 5)
        # ... and each ended episode is in this run's episode log with its outcome and length.
        path = rospy.get_param("~episode_log")
        logged = {}
        deadline = time.monotonic() + 10.0
        while time.monotonic() < deadline and len(logged) < 3:
            if os.path.exists(path):
                with open(path) as f:
                    logged = {j["episode_index"]: j for j in map(json.loads, f.read().splitlines())}
            time.sleep(0.2)
        for e in first:
            self.assertIn(e.episode_index, logged, f"episode {e.episode_index} not in {path}")
            j = logged[e.episode_index]
            self.assertEqual(j["outcome"], ENDED[e.outcome])
            self.assertEqual(j["steps"], e.step)
            self.assertIn("min_clearance_m", j)  # the episode's least true clearance

    def test_no_node_of_the_stack_reads_the_ground_truth(self):
        """The sim's ground_truth/* topics are for evaluation: with the whole stack up, no node
        subscribes to them (the policy, the filter and the guide read sensors and odom only)."""
        deadline = time.monotonic() + 30.0
        while time.monotonic() < deadline:  # the stack is up once its manager reads odom
            _, subs, _ = rosgraph.Master(rospy.get_name()).getSystemState()
            if dict(subs).get(rospy.resolve_name("odom")):
                break
            time.sleep(0.2)
        else:
            self.fail("the stack never subscribed to odom")
        for topic, nodes in subs:
            self.assertFalse("ground_truth" in topic and nodes, f"{topic} read by {nodes}")


if __name__ == "__main__":
    rospy.init_node("test_sim_navigation")
    rostest.rosrun("uav_fusion_nav", "sim_navigation_smoke", SimNavigationSmokeTest)
