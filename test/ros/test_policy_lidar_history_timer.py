#!/usr/bin/python3
"""rostest: in decision_mode timer with ~episode_sync (the sim's free mode), the policy nodelet
restarts its observation (here a K = 3 LiDAR history) at each episode's start, at the first tick
at which every input is stamped at or after that start; a tick whose inputs include one of the
last episode is skipped, so the new episode's history never starts with the old world's scan.

Each decision is compared with the TorchScript actor on the scans the test expects (and the
expectation checked to be sharp), as in test_policy_lidar_history.py.
"""

import numpy as np
import rospy
import rostest
from uav_fusion_nav.msg import EpisodeStatus

from rostest_helpers import wait_connected, wait_until
from test_policy_episode_sync import PolicyEpisodeSyncTest
from test_policy_lidar_history import PolicyLidarHistoryTest, scan_m
from test_policy_nodelet import WAIT_S, PolicyHarness


class PolicyLidarHistoryTimerTest(PolicyHarness):
    clock_t = 1.0

    @classmethod
    def setUpClass(cls):
        super().setUpClass()
        cls.episode = rospy.Publisher("episode", EpisodeStatus, queue_size=10)
        wait_connected(publishers=(cls.episode,), tick=lambda: cls.set_time(1.0))

    status = PolicyEpisodeSyncTest.status
    want = PolicyLidarHistoryTest.want
    assert_command = PolicyLidarHistoryTest.assert_command

    def advance(self, until):
        """A tick for wait_until: the clock 0.1 s on at each call (the nodelet's timer fires every
        0.4 s of it), at most to `until`."""

        def tick():
            type(self).clock_t = min(round(self.clock_t + 0.1, 6), until)
            self.set_time(self.clock_t)

        return tick

    def send_inputs(self, t, k, odom_t=None):
        scan, feat, odom = self.inputs(t)
        scan.ranges = scan_m(k).tolist()
        self.scan.publish(scan)
        self.feat.publish(feat)
        self.odom.publish(self.inputs(odom_t)[2] if odom_t is not None else odom)

    def decide(self, t, k, step):
        """Status (episode step) and inputs of time t with scan k; the timer's decision on them."""
        type(self).clock_t = max(self.clock_t, t)
        self.set_time(self.clock_t)
        self.status(t, step)
        self.send_inputs(t, k)
        stamp = rospy.Time.from_sec(t)
        got = wait_until(self.cv, lambda: self.decisions_of(stamp), WAIT_S, self.advance(t + 2.0))
        self.assertTrue(got, f"no timer decision on the inputs of t = {t}")
        s = got[0]
        return np.array([s.command.linear.x, s.command.angular.z])

    def test_1_the_history_is_the_scans_decided_on_oldest_first(self):
        self.assert_command(self.decide(1.0, 1, 0), self.want(1, 1, 1), None, "decision 1")
        self.assert_command(self.decide(1.8, 2, 1), self.want(1, 1, 2), (2, 1, 1), "decision 2")

    def test_2_an_episode_start_fills_the_history_with_its_first_scan(self):
        self.assert_command(self.decide(2.6, 3, 0), self.want(3, 3, 3), (1, 2, 3), "first")
        self.assert_command(self.decide(3.4, 4, 1), self.want(3, 3, 4), (2, 3, 4), "second")

    def test_3_a_tick_with_an_input_of_the_last_episode_is_skipped(self):
        # a new episode at 4.2: its scan and features come, the odometry is still the last
        # episode's (3.4): no decision however many ticks pass
        type(self).clock_t = max(self.clock_t, 4.2)
        self.set_time(self.clock_t)
        with self.cv:
            before = len([s for s in self.stats if not s.stale])
        self.status(4.2, 0)
        self.send_inputs(4.2, 5, odom_t=3.4)
        tick = self.advance(self.clock_t + 1.2)
        for _ in range(12):  # three decision periods of the clock
            tick()
            with self.cv:
                self.cv.wait(0.05)
        with self.cv:
            after = len([s for s in self.stats if not s.stale])
        self.assertEqual(after, before, "decided on a set with the last episode's odometry")
        # the odometry of the new episode comes: the decision restarts the history with s5
        self.assert_command(self.decide(4.2, 5, 0), self.want(5, 5, 5), (3, 4, 5), "after skip")


if __name__ == "__main__":
    rospy.init_node("test_policy_lidar_history_timer")
    rostest.rosrun("uav_fusion_nav", "policy_lidar_history_timer", PolicyLidarHistoryTimerTest)
