#!/usr/bin/python3
"""rostest: the policy nodelet with a model on K = 3 LiDAR frames decides on the three scans it
decided on, oldest first, as the simulator's observation stacks them: the first decision (and the
first after time ran backwards, and with ~episode_sync the first of each episode) fills all three
with its scan. Without episode_sync an episode start is not seen: the history goes on.

Each decision is compared with the TorchScript actor on the concatenation of the scans the test
expects; that the expectation is sharp is checked too (the reversed order, or a history that was
not started over, gives another command).
"""

import numpy as np
import rospy
import rostest
import torch
from uav_fusion_nav.msg import EpisodeStatus

from rostest_helpers import wait_connected
from test_policy_episode_sync import PolicyEpisodeSyncTest
from test_policy_nodelet import PolicyHarness

K, BINS = 3, 128
GOAL_STATE = torch.tensor([[10 / 30, 0.5, 1.0, 0.5, 0.5]])  # goal (10, 0) from the origin, +x


def scan_m(k):
    """Scan k: ranges in [1, 9] m (within the normalisation range), one pattern per k."""
    return np.random.default_rng(100 + k).uniform(1.0, 9.0, BINS).astype(np.float32)


class PolicyLidarHistoryTest(PolicyHarness):
    @classmethod
    def setUpClass(cls):
        super().setUpClass()
        cls.episode_sync = rospy.get_param("~episode_sync")
        cls.episode = rospy.Publisher("episode", EpisodeStatus, queue_size=10)
        if cls.episode_sync:  # without it the nodelet does not subscribe
            wait_connected(publishers=(cls.episode,), tick=lambda: cls.set_time(1.0))

    status = PolicyEpisodeSyncTest.status

    def want(self, *scans):
        """The actor on the scans (k indices, oldest first) as its [1, 384] LiDAR input."""
        lidar = torch.from_numpy(np.concatenate([scan_m(k) / 10.0 for k in scans]))[None]
        with torch.no_grad():
            return self.actor(lidar, torch.full((1, 128), 0.1), GOAL_STATE)[0].numpy()

    def decide(self, t, k, step):
        """Status (episode step) and inputs of time t with scan k; the decision's command."""
        self.set_time(t)
        self.status(t, step)
        scan, feat, odom = self.inputs(t)
        scan.ranges = scan_m(k).tolist()
        for msg, pub in zip((scan, feat, odom), (self.scan, self.feat, self.odom), strict=True):
            pub.publish(msg)
        s = self.wait_decision(t)
        return np.array([s.command.linear.x, s.command.angular.z])

    def assert_command(self, got, want, other, what):
        np.testing.assert_allclose(got, want, atol=1e-5, err_msg=what)
        # the expectation is sharp: the alternative history gives another command
        if other is not None:
            self.assertGreater(float(np.abs(self.want(*other) - want).max()), 1e-4, what)

    def test_1_the_history_is_the_scans_decided_on_oldest_first(self):
        # an episode starts at t = 1.0 (also the nodelet's first decision): s1 fills the history
        self.assert_command(self.decide(1.0, 1, 0), self.want(1, 1, 1), None, "decision 1")
        self.assert_command(self.decide(1.4, 2, 1), self.want(1, 1, 2), (2, 1, 1), "decision 2")
        self.assert_command(self.decide(1.8, 3, 2), self.want(1, 2, 3), (3, 2, 1), "decision 3")
        # the ring wraps: s1 is dropped
        self.assert_command(self.decide(2.2, 4, 3), self.want(2, 3, 4), (4, 3, 2), "decision 4")

    def test_2_an_episode_start_fills_the_history_with_its_first_scan(self):
        # step 0 at t = 2.6: with episode_sync nothing of the last episode's scans (2, 3, 4)
        # survives; without it the episode start is not seen
        new, old = ((5, 5, 5), (3, 4, 5)) if self.episode_sync else ((3, 4, 5), (5, 5, 5))
        self.assert_command(self.decide(2.6, 5, 0), self.want(*new), old, "first")
        new, old = ((5, 5, 6), (4, 5, 6)) if self.episode_sync else ((4, 5, 6), (5, 5, 6))
        self.assert_command(self.decide(3.0, 6, 1), self.want(*new), old, "second")

    def test_3_time_running_backwards_starts_the_history_over(self):
        # 1.5 s back (a looping bag, a restarted sim), mid-episode (step 7): the nodelet starts
        # over as at start-up
        self.assert_command(self.decide(1.5, 7, 7), self.want(7, 7, 7), (5, 6, 7), "after jump")
        self.assert_command(self.decide(1.9, 8, 8), self.want(7, 7, 8), (6, 7, 8), "after + 1")


if __name__ == "__main__":
    rospy.init_node("test_policy_lidar_history")
    rostest.rosrun("uav_fusion_nav", "policy_lidar_history", PolicyLidarHistoryTest)
