#!/usr/bin/python3
"""rostest: the policy nodelet decides once per input set, stops on stale inputs, drops bad ones
(a scan of the wrong size or bin layout, features of another model), honours sync_tolerance_s,
takes a goal in another frame through tf.

Every input set carries a stamp of its own and each check reads the decision of that stamp
(DecisionStats.header.stamp is the newest input stamp of the set it decided on). That nothing was
decided on a set is proven by the decision of a later good set arriving with no decision of the
first set's stamp before it (one connection, in order); a dropped input is first seen dropped by
its cause on /diagnostics (period 0.2 s in the launch), so the sets reach the nodelet in order.
"""

import json
import threading
import unittest

import numpy as np
import rospy
import rostest
import tf2_ros
import torch
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, TransformStamped, Twist
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import LaserScan
from uav_fusion_nav.msg import DecisionStats, DepthFeatures

from rostest_helpers import wait_connected, wait_until

WAIT_S = 20.0  # s of wall time: the bound on any one wait


class PolicyHarness(unittest.TestCase):
    """The policy nodelet's inputs and answers on sim time driven by the test (no tests of its
    own: test_policy_timer.py builds on it too)."""

    @classmethod
    def setUpClass(cls):
        cls.clock = rospy.Publisher("/clock", Clock, queue_size=10)
        cls.set_time(1.0)
        cls.cmds, cls.stats = [], []
        cls.diag = []  # values of each policy status on /diagnostics
        cls.cv = threading.Condition()
        rospy.Subscriber("/diagnostics", DiagnosticArray, cls.on_diagnostics)
        cmd_sub = rospy.Subscriber("cmd_vel_raw", Twist, cls.on, callback_args=cls.cmds)
        stats_sub = rospy.Subscriber(
            "decision_stats", DecisionStats, cls.on, callback_args=cls.stats
        )
        cls.scan = rospy.Publisher("scan_128", LaserScan, queue_size=5)
        cls.feat = rospy.Publisher("depth_features", DepthFeatures, queue_size=5)
        cls.odom = rospy.Publisher("odom", Odometry, queue_size=5)
        cls.goal = rospy.Publisher("goal", PoseStamped, queue_size=1, latch=True)
        # Both directions: the nodelet hears the inputs (and the clock: other nodes of the launch
        # subscribe /clock too, so the manager itself), the test hears its answers.
        wait_connected(
            publishers=(cls.scan, cls.feat, cls.odom, cls.goal),
            subscribers=(cmd_sub, stats_sub),
            tick=lambda: cls.set_time(1.0),
        )
        wait_connected(publishers=(cls.clock,), node="/manager", tick=lambda: cls.set_time(1.0))
        model_dir = rospy.get_param("~model_dir")
        cls.model_id = json.loads(open(f"{model_dir}/manifest.json").read())["model_id"]
        cls.actor = torch.jit.load(f"{model_dir}/actor.pt")
        goal = PoseStamped()
        goal.header.frame_id = "odom"
        goal.pose.position.x, goal.pose.position.y = 10.0, 0.0
        goal.pose.orientation.w = 1.0
        # The goal may come after test_1's inputs: the nodelet then decides on the goal's arrival.
        cls.goal.publish(goal)

    @classmethod
    def set_time(cls, t):
        cls.clock.publish(Clock(clock=rospy.Time.from_sec(t)))

    @classmethod
    def on(cls, msg, store):
        with cls.cv:
            store.append(msg)
            cls.cv.notify_all()

    @classmethod
    def on_diagnostics(cls, msg):
        with cls.cv:
            for s in msg.status:
                if s.name.startswith("policy"):
                    cls.diag.append({kv.key: kv.value for kv in s.values})
            cls.cv.notify_all()

    def dropped(self, topic, cause):
        """The nodelet's latest count of messages on `topic` dropped for `cause` (0 before any)."""
        with self.cv:
            values = self.diag[-1] if self.diag else {}
            return int(values.get(f"{topic}: dropped ({cause})", 0))

    def decisions_of(self, stamp):
        """The decisions (not the watchdog's stale zero commands) on the inputs of `stamp`."""
        with self.cv:
            return [s for s in self.stats if not s.stale and s.header.stamp == stamp]

    def wait_decision(self, t):
        """Waits for the decision on the inputs of time `t` and returns it."""
        stamp = rospy.Time.from_sec(t)
        got = wait_until(self.cv, lambda: self.decisions_of(stamp), WAIT_S)
        self.assertTrue(got, f"no decision on the inputs of t = {t}")
        return got[0]

    def inputs(self, t, bins=128, model_id=None, bin0_rad=-np.pi):
        stamp = rospy.Time.from_sec(t)
        # the layout of the model's bins: `bins` beams over 360 deg, bin 0 from -pi
        inc = 2 * np.pi / bins
        scan = LaserScan(
            ranges=[5.0] * bins, range_max=10.0, angle_min=bin0_rad + inc / 2, angle_increment=inc
        )
        scan.header.stamp, scan.header.frame_id = stamp, "base_link"
        feat = DepthFeatures(
            model_id=model_id or self.model_id, features=[0.1] * 128, frames_valid=4
        )
        feat.header.stamp = stamp
        odom = Odometry()
        odom.header.stamp, odom.header.frame_id = stamp, "odom"
        odom.pose.pose.orientation.w = 1.0
        return scan, feat, odom

    def send(self, t, **kw):
        self.set_time(t)
        for msg, pub in zip(self.inputs(t, **kw), (self.scan, self.feat, self.odom), strict=True):
            pub.publish(msg)

    def send_spread(self, t_scan, t_feat, t_odom):
        """One input per topic, each with its own stamp (the clock at the newest)."""
        self.set_time(max(t_scan, t_feat, t_odom))
        self.scan.publish(self.inputs(t_scan)[0])
        self.feat.publish(self.inputs(t_feat)[1])
        self.odom.publish(self.inputs(t_odom)[2])


class PolicyNodeletTest(PolicyHarness):
    def test_1_one_decision_per_input_set_equal_to_the_model(self):
        self.send(1.0)
        s = self.wait_decision(1.0)
        self.assertFalse(s.stale)
        # state: d = 10 / 30, theta 0 -> sin 0.5, cos 1.0; v = w = 0 -> 0.5
        state = torch.tensor([[10 / 30, 0.5, 1.0, 0.5, 0.5]])
        with torch.no_grad():
            a = self.actor(torch.full((1, 128), 0.5), torch.full((1, 128), 0.1), state)[0].numpy()
        np.testing.assert_allclose([s.command.linear.x, s.command.angular.z], a, atol=1e-5)

        # The same set heard again (each message re-delivered, as the lockstep sim republishes a
        # state nobody answered) is no new set: no second decision, but its command once more (a
        # command lost on the way would otherwise stall the loop). On each topic the repeat comes
        # before the set of t = 1.2, so once the decision of 1.2 is in, so is the repeat.
        def vw(c):
            return (c.linear.x, c.angular.z)

        decided = vw(s.command)
        self.assertTrue(wait_until(self.cv, lambda: decided in map(vw, self.cmds), WAIT_S))
        with self.cv:
            n0 = [vw(c) for c in self.cmds].index(decided) + 1  # commands after the decision's
        self.send(1.0)
        self.send(1.2)
        s2 = self.wait_decision(1.2)
        self.assertEqual(len(self.decisions_of(rospy.Time.from_sec(1.0))), 1)
        self.assertTrue(wait_until(self.cv, lambda: len(self.cmds) >= n0 + 2, WAIT_S))
        with self.cv:
            after = [vw(c) for c in self.cmds[n0:]]
        self.assertEqual(after, [decided, vw(s2.command)], "the repeat's command, then 1.2's")

    def test_2_inputs_of_the_wrong_size_or_model_are_dropped(self):
        # Each bad set: its bad message is seen dropped for its cause before the next set goes.
        for t, kw, topic, cause in (
            (2.0, {"bins": 64}, "/scan_128", "size"),
            (2.2, {"bin0_rad": 0.0}, "/scan_128", "layout"),  # bins from 0 rad, not -pi
            (2.4, {"model_id": "another_model"}, "/depth_features", "model_id"),
        ):
            before = self.dropped(topic, cause)
            self.send(t, **kw)
            counted = wait_until(
                self.cv,
                lambda topic=topic, cause=cause, before=before: self.dropped(topic, cause) > before,
                WAIT_S,
            )
            self.assertTrue(counted, f"t = {t}: no drop on {topic} ({cause}) reported")
        # The next good set is decided on, and no bad set was before it.
        self.send(2.8)
        self.assertFalse(self.wait_decision(2.8).stale)
        for t in (2.0, 2.2, 2.4):
            self.assertEqual(
                self.decisions_of(rospy.Time.from_sec(t)), [], f"decided on the bad set of {t}"
            )

    def test_3_stale_inputs_send_zero_velocity(self):
        with self.cv:
            n_stats, n_cmds = len(self.stats), len(self.cmds)
        self.send(3.0)
        last = rospy.Time.from_sec(3.0)

        def first(store, since, pred):
            return next((m for m in store[since:] if pred(m)), None)

        # The decision on the last good inputs (stamped with them), before the clock runs on.
        good = wait_until(
            self.cv,
            lambda: first(self.stats, n_stats, lambda s: s.header.stamp == last),
            WAIT_S,
        )
        self.assertIsNotNone(good, "no decision on the inputs of t = 3.0")
        self.assertFalse(good.stale, "the decision on fresh inputs is flagged stale")
        decided = (good.command.linear.x, good.command.angular.z)
        self.assertNotEqual(decided, (0.0, 0.0), "the decision must differ from a stop")
        # The clock runs on, the inputs do not: the watchdog flags them stale and stops the UAV.
        t = [3.0]

        def tick():
            t[0] += 0.1
            self.set_time(t[0])

        stale = wait_until(
            self.cv,
            lambda: first(self.stats, n_stats, lambda s: s.stale and s.header.stamp > last),
            10.0,
            tick=tick,
        )
        self.assertIsNotNone(stale, f"no stale decision up to t = {t[0]:.1f}")
        self.assertEqual((stale.command.linear.x, stale.command.angular.z), (0.0, 0.0))
        self.assertGreater(stale.max_input_age_ms, 500.0)  # stale_timeout_s 0.5
        self.assertGreater(stale.header.stamp.to_sec(), 3.5)

        # On cmd_vel_raw (in order): the decision's command, then a zero one. Between the decision
        # of t = 2.8 (the same command) and this one, nothing else was sent.
        def zero_after_decision():
            cmds = [(c.linear.x, c.angular.z) for c in self.cmds[n_cmds:]]
            if decided not in cmds:
                return False
            return (0.0, 0.0) in cmds[cmds.index(decided) + 1 :]

        self.assertTrue(
            wait_until(self.cv, zero_after_decision, 5.0, tick=tick),
            "cmd_vel_raw: no zero command after the decision",
        )

    def test_4_inputs_further_apart_than_the_sync_tolerance_are_not_decided_on(self):
        # sync_tolerance_s is 0.05 (the default). Past test_3's clock: fresh stamps.
        t = 20.0
        self.send_spread(t, t, t + 0.1)  # odometry 0.1 s after the others: not one set
        self.send(t + 0.2)  # a set
        self.wait_decision(t + 0.2)
        # a decision on the spread inputs would carry their newest stamp
        self.assertEqual(self.decisions_of(rospy.Time.from_sec(t + 0.1)), [])
        self.assertEqual(self.decisions_of(rospy.Time.from_sec(t)), [])
        # within the tolerance it is one set, decided on with its newest stamp
        self.send_spread(t + 0.40, t + 0.43, t + 0.42)
        self.assertFalse(self.wait_decision(t + 0.43).stale)

    def test_5_a_goal_in_another_frame_is_transformed_into_odom(self):
        # map's origin at (2, 3) in odom, its axes turned by 90 deg: the goal (3, -4) in map is
        # (2 + 4, 3 + 3) = (6, 6) in odom
        tf = TransformStamped()
        tf.header.frame_id, tf.child_frame_id = "odom", "map"
        tf.transform.translation.x, tf.transform.translation.y = 2.0, 3.0
        tf.transform.rotation.z = tf.transform.rotation.w = np.sqrt(0.5)
        broadcaster = tf2_ros.StaticTransformBroadcaster()
        broadcaster.sendTransform(tf)
        wait_connected(publishers=(broadcaster.pub_tf,), node="/manager")
        goal = PoseStamped()
        goal.header.frame_id = "map"
        goal.pose.position.x, goal.pose.position.y = 3.0, -4.0
        goal.pose.orientation.w = 1.0
        d, bearing = np.hypot(6.0, 6.0), np.arctan2(6.0, 6.0)  # UAV at the origin, facing +x
        state = torch.tensor(
            [[d / 30, 0.5 * (np.sin(bearing) + 1), 0.5 * (np.cos(bearing) + 1), 0.5, 0.5]],
            dtype=torch.float32,
        )
        with torch.no_grad():
            want = self.actor(torch.full((1, 128), 0.5), torch.full((1, 128), 0.1), state)[0]
        # The tf may reach the nodelet after the goal (two connections): a goal it cannot place
        # is dropped as no_transform and the old one stays, so send the goal until it is taken.
        t = 30.0
        for _ in range(20):
            dropped = self.dropped("/goal", "no_transform")
            self.goal.publish(goal)
            t += 0.4
            self.send(t)
            s = self.wait_decision(t)
            got = [s.command.linear.x, s.command.angular.z]
            if np.allclose(got, want.numpy(), atol=1e-5):
                break
            # not taken: it must have been dropped for want of the transform, nothing else
            self.assertTrue(
                wait_until(
                    self.cv, lambda d0=dropped: self.dropped("/goal", "no_transform") > d0, WAIT_S
                ),
                f"the map goal was neither taken nor dropped (command {got}, want {want})",
            )
        np.testing.assert_allclose(got, want.numpy(), atol=1e-5)
        # and it differs from the decision on the old goal (10, 0) in odom
        old = torch.tensor([[10 / 30, 0.5, 1.0, 0.5, 0.5]])
        with torch.no_grad():
            before = self.actor(torch.full((1, 128), 0.5), torch.full((1, 128), 0.1), old)[0]
        self.assertGreater(float((want - before).abs().max()), 1e-3)


if __name__ == "__main__":
    rospy.init_node("test_policy_nodelet")
    rostest.rosrun("uav_fusion_nav", "policy_nodelet", PolicyNodeletTest)
