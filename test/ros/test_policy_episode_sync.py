#!/usr/bin/python3
"""rostest: the policy nodelet with episode_sync decides on an episode's first state only with
that episode's goal, and on any state only once its EpisodeStatus has arrived.

Behind the lockstep sim the goal, the status and the sensors are separate connections: the first
state of an episode can reach the nodelet before the episode's goal. Without episode_sync it
decided on the previous episode's goal (the harness's ROS path then flew a slightly different
first decision). Each "no decision yet" below is read after the nodelet has counted the inputs
on /diagnostics (so their callbacks have run) and a further second of wall time for a decision
to arrive.
"""

import time

import numpy as np
import rospy
import rostest
import torch
from geometry_msgs.msg import PoseStamped
from uav_fusion_nav.msg import EpisodeStatus

from rostest_helpers import wait_connected, wait_until
from test_policy_nodelet import WAIT_S, PolicyHarness

SETTLE_S = 1.0  # s of wall time a decision would have had to arrive


class PolicyEpisodeSyncTest(PolicyHarness):
    @classmethod
    def setUpClass(cls):
        super().setUpClass()
        cls.episode = rospy.Publisher("episode", EpisodeStatus, queue_size=10)
        wait_connected(publishers=(cls.episode,), tick=lambda: cls.set_time(1.0))

    def received(self, topic):
        with self.cv:
            return int(self.diag[-1].get(f"{topic}: received", 0)) if self.diag else 0

    def status(self, t, step):
        s = EpisodeStatus(outcome=EpisodeStatus.RUNNING, step=step)
        s.header.stamp, s.header.frame_id = rospy.Time.from_sec(t), "odom"
        self.episode.publish(s)

    def publish_goal(self, x, y, t=None):
        g = PoseStamped()
        g.header.frame_id = "odom"
        if t is not None:
            g.header.stamp = rospy.Time.from_sec(t)
        g.pose.position.x, g.pose.position.y = x, y
        g.pose.orientation.w = 1.0
        self.goal.publish(g)

    def want(self, gx, gy):
        """The actor's command at the origin facing +x for the goal (gx, gy) (the inputs' scan
        and features)."""
        d, b = np.hypot(gx, gy), np.arctan2(gy, gx)
        state = torch.tensor(
            [[d / 30, 0.5 * (np.sin(b) + 1), 0.5 * (np.cos(b) + 1), 0.5, 0.5]], dtype=torch.float32
        )
        with torch.no_grad():
            return self.actor(torch.full((1, 128), 0.5), torch.full((1, 128), 0.1), state)[0]

    def command(self, s):
        return [s.command.linear.x, s.command.angular.z]

    def send_counted(self, t):
        """Sends the inputs of t and waits until the nodelet has counted them, then SETTLE_S."""
        before = (self.received("/scan_128"), self.received("/odom"))
        self.send(t)
        self.assertTrue(
            wait_until(
                self.cv,
                lambda: self.received("/scan_128") > before[0]
                and self.received("/odom") > before[1],
                WAIT_S,
            ),
            f"the inputs of t = {t} were never counted",
        )
        time.sleep(SETTLE_S)

    def test_1_an_episode_start_waits_for_the_episode_goal(self):
        a, b = (10.0, 0.0), (0.0, 10.0)
        self.assertGreater(float((self.want(*a) - self.want(*b)).abs().max()), 1e-3)
        # episode 1: goal, status and inputs of t = 1.0
        self.publish_goal(*a, t=1.0)
        self.status(1.0, 0)
        self.send(1.0)
        np.testing.assert_allclose(self.command(self.wait_decision(1.0)), self.want(*a), atol=1e-5)
        # episode 2 starts at t = 1.4: its status and first state arrive before its goal
        self.status(1.4, 0)
        self.send_counted(1.4)
        self.assertEqual(self.decisions_of(rospy.Time.from_sec(1.4)), [], "decided on the old goal")
        self.publish_goal(*b, t=1.4)
        np.testing.assert_allclose(self.command(self.wait_decision(1.4)), self.want(*b), atol=1e-5)
        self.assertEqual(len(self.decisions_of(rospy.Time.from_sec(1.4))), 1)

    def test_2_a_state_waits_for_its_status(self):
        self.send_counted(2.0)  # episode 2, step 2: its status not sent yet
        self.assertEqual(self.decisions_of(rospy.Time.from_sec(2.0)), [], "decided before status")
        self.status(2.0, 2)
        np.testing.assert_allclose(
            self.command(self.wait_decision(2.0)), self.want(0.0, 10.0), atol=1e-5
        )

    def test_3_an_unstamped_goal_always_counts(self):
        # a new episode at t = 3.0 and a goal without a stamp (a user's): decided on at once
        self.publish_goal(10.0, 0.0)
        self.status(3.0, 0)
        self.send(3.0)
        s = self.wait_decision(3.0)
        np.testing.assert_allclose(self.command(s), self.want(10.0, 0.0), atol=1e-5)


if __name__ == "__main__":
    rospy.init_node("test_policy_episode_sync")
    rostest.rosrun("uav_fusion_nav", "policy_episode_sync", PolicyEpisodeSyncTest)
