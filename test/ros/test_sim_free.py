#!/usr/bin/python3
"""rostest: the sim nodelet in free mode (sim_free.test: real_time_factor 4, cmd_timeout_s 8).

A wall timer steps the sim whether or not commands come: sim time runs at about the real-time
factor times wall time; a command holds until it is older than cmd_timeout_s (sim time), then the
UAV hovers; a non-finite cmd_vel counts as zero at once. The UAV is turned in place (v 0, w 0.5
rad/s: no obstacle comes nearer), each test in an episode of its own (reset_episode), and every
state is read from odom and the episode status of its stamp (sim time only grows: a stamp names
one state). The bounds on when the UAV stops are in sim time, from the /clock the test had seen
when it sent its last command (the sim heard it no earlier), so a slow machine cannot break them.
"""

import math
import threading
import time
import unittest

import rospy
import rostest
from geometry_msgs.msg import Twist, Vector3
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from uav_fusion_nav.msg import EpisodeStatus
from uav_fusion_nav.srv import ResetEpisode

from rostest_helpers import wait_connected, wait_until

WAIT_S = 30.0  # s of wall time: the bound on any one wait
FACTOR = 4.0  # real_time_factor in sim_free.test
TIMEOUT_S = 8.0  # cmd_timeout_s in sim_free.test (sim seconds)
W = 0.5  # rad/s: the turn the test commands
TURNING, STOPPED = 0.05, 0.01  # |w - W| and |v|, |w| tolerances (rad/s, m/s)


def yaw(odom):
    q = odom.pose.pose.orientation
    return 2.0 * math.atan2(q.z, q.w)


class SimFreeTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.cv = threading.Condition()
        cls.clocks = []  # (wall s at arrival, /clock s)
        cls.odoms = []  # every odom, in order
        cls.statuses = {}  # stamp -> EpisodeStatus
        subs = [
            rospy.Subscriber("/clock", Clock, cls.on_clock),
            rospy.Subscriber("odom", Odometry, cls.on_odom),
            rospy.Subscriber("episode", EpisodeStatus, cls.on_status),
        ]
        cls.cmd = rospy.Publisher("cmd_vel", Twist, queue_size=1)
        rospy.wait_for_service("reset_episode", timeout=WAIT_S)
        cls.reset_srv = rospy.ServiceProxy("reset_episode", ResetEpisode)
        wait_connected(publishers=(cls.cmd,), subscribers=subs)

    @classmethod
    def on_clock(cls, msg):
        with cls.cv:
            cls.clocks.append((time.monotonic(), msg.clock))
            cls.cv.notify_all()

    @classmethod
    def on_odom(cls, msg):
        with cls.cv:
            cls.odoms.append(msg)
            cls.cv.notify_all()

    @classmethod
    def on_status(cls, msg):
        with cls.cv:
            cls.statuses[msg.header.stamp] = msg
            cls.cv.notify_all()

    # ---- helpers -----------------------------------------------------------------------------
    def now(self):
        """The newest sim time the test has seen (/clock)."""
        with self.cv:
            return self.clocks[-1][1]

    def reset(self, index):
        res = self.reset_srv("", 3, index)
        self.assertTrue(res.success, res.message)
        return res.status.header.stamp

    def states_after(self, stamp):
        """The odoms newer than `stamp`, in order."""
        with self.cv:
            return [o for o in self.odoms if o.header.stamp > stamp]

    def send(self, v, w):
        """Publishes one command; returns the sim time seen when it went out."""
        sent = self.now()
        self.cmd.publish(Twist(linear=Vector3(v, 0, 0), angular=Vector3(0, 0, w)))
        return sent

    def turn(self, since):
        """Commands the turn (again on every tick) until a state after `since` turns at W;
        returns the sim time seen when the last turn command went out and the stamp of the state
        before that first turning one (odometry comes between physics steps too, so the states
        right after a reset are at rest before the command takes)."""
        sent = []

        def tick():
            sent.append(self.send(0.0, W))

        def first_turning():
            states = self.states_after(since)
            k = next(
                (i for i, o in enumerate(states) if abs(o.twist.twist.angular.z - W) < TURNING),
                None,
            )
            return None if k is None else (states[k - 1].header.stamp if k > 0 else since)

        before_turning = wait_until(self.cv, first_turning, WAIT_S, tick=tick, tick_period_s=0.05)
        self.assertTrue(before_turning, f"the UAV does not turn ({len(sent)} commands sent)")
        return sent[-1], before_turning

    def wait_stopped(self, since, index):
        """Waits for the first state after `since` at rest (in episode `index`, not the next
        episode's start) and one more state after it; returns (first slowed state, the stop)."""

        def at_rest(o):
            return abs(o.twist.twist.angular.z) < STOPPED and abs(o.twist.twist.linear.x) < STOPPED

        def stop_and_next():
            states = self.states_after(since)
            k = next((i for i, o in enumerate(states) if at_rest(o)), None)
            return (states, k) if k is not None and k + 1 < len(states) else None

        got = wait_until(self.cv, stop_and_next, WAIT_S)
        self.assertIsNotNone(got, f"the UAV does not stop (sim time {self.now().to_sec():.1f})")
        states, k = got
        stop = states[k]
        status = wait_until(self.cv, lambda: self.statuses.get(stop.header.stamp), WAIT_S)
        self.assertIsNotNone(status, "no episode status of the stop's stamp")
        self.assertEqual(status.episode_index, index, "stopped only by the next episode")
        self.assertGreater(status.step, 0)
        self.assertEqual(status.outcome, EpisodeStatus.RUNNING)
        # At rest it stays: the next state has not turned on.
        self.assertTrue(at_rest(states[k + 1]))
        self.assertAlmostEqual(yaw(states[k + 1]), yaw(stop), delta=1e-3)
        slowed = next(o for o in states if o.twist.twist.angular.z < W - TURNING)
        return slowed, stop

    # ---- tests -------------------------------------------------------------------------------
    def test_1_sim_time_runs_at_the_real_time_factor(self):
        self.assertTrue(wait_until(self.cv, lambda: self.clocks, WAIT_S), "no /clock")
        with self.cv:
            w0, c0 = self.clocks[-1]
        # A window of 4 s of wall time (a measurement, not a stand-in for a condition).
        self.assertTrue(
            wait_until(self.cv, lambda: self.clocks[-1][0] - w0 >= 4.0, WAIT_S),
            "/clock stopped",
        )
        with self.cv:
            w1, c1 = self.clocks[-1]
        ratio = (c1 - c0).to_sec() / (w1 - w0)
        rospy.loginfo("sim/wall %.2f over %.1f s of wall time", ratio, w1 - w0)
        # About 4 on an idle machine; a loaded one steps late (never early): well above 2, the
        # factor 1 a sim ignoring it would give, and below 1.5 x 4.
        self.assertGreater(ratio, FACTOR / 2, f"sim/wall {ratio:.2f}")
        self.assertLess(ratio, 1.5 * FACTOR, f"sim/wall {ratio:.2f}")

    def test_2_the_uav_hovers_once_the_command_is_older_than_the_timeout(self):
        start = self.reset(index=1)
        last, turning = self.turn(start)  # ... then no more commands
        slowed, stop = self.wait_stopped(turning, 1)
        # The sim heard the last command at `last` or later: it held it for the timeout.
        held = (slowed.header.stamp - last).to_sec()
        rospy.loginfo("the command held %.1f s of sim time (timeout %.1f s)", held, TIMEOUT_S)
        self.assertGreaterEqual(held, TIMEOUT_S, "the UAV slowed before the command timed out")

    def test_3_a_non_finite_cmd_vel_counts_as_zero(self):
        start = self.reset(index=2)
        last, turning = self.turn(start)
        self.send(float("nan"), W)
        slowed, stop = self.wait_stopped(turning, 2)
        # Stopped at once: long before the last good command (sent at `last`) timed out.
        after = (stop.header.stamp - last).to_sec()
        rospy.loginfo("at rest %.1f s of sim time after the last good command", after)
        self.assertLess(after, TIMEOUT_S, "the NaN command was not a stop")


if __name__ == "__main__":
    rospy.init_node("test_sim_free")
    rostest.rosrun("uav_fusion_nav", "sim_free", SimFreeTest)
