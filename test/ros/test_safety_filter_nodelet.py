#!/usr/bin/python3
"""rostest: the safety_filter nodelet passes free commands, changes one into a wall, stops on stale
input, stops on a non-finite command.

Every step waits on what the filter reports (SafetyStatus: its stamp is the filter's clock, its
action what it did) rather than on time: the inputs count as arrived once a harmless command is
answered at their time and not STALE (the cloud then is mapped: its stamp is the map's).
"""

import math
import struct
import threading
import time
import unittest

import rospy
import rostest
import tf2_ros
from geometry_msgs.msg import TransformStamped, Twist, Vector3
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import PointCloud2, PointField
from uav_fusion_nav.msg import EpisodeStatus, SafetyStatus

from rostest_helpers import POLL_S, hover_odometry, wait_connected, wait_until

WAIT_S = 20.0  # s of wall time: the bound on any one wait
# One return beyond max_range_m (5 m): nothing is mapped near the UAV.
FREE = [(8.0, 3.0, 0.0)]
# A wall across the path 1.5 m ahead (sensor frame = odom frame 1.5 m up): at 1 m/s, a command of
# 1 m/s held for 0.4 s and then braked at 2 m/s^2 would end within 1.0 m (d_coll) of it.
WALL_X = 1.5
WALL = [(WALL_X, 0.1 * k, 0.0) for k in range(-20, 21)]
# A near stop: answered without a change (or only a slower one) wherever the UAV is.
HARMLESS = (0.0, 0.05)
D_COLL = 1.0  # config/sim.yaml episode.d_coll_m: the clearance the filter keeps


def cloud(points, t, frame="sensor"):
    msg = PointCloud2()
    msg.header.frame_id = frame  # "sensor": a static sensor frame 1.5 m above odom's origin
    msg.header.stamp = rospy.Time.from_sec(t)
    msg.height, msg.width = 1, len(points)
    msg.fields = [PointField(n, 4 * i, PointField.FLOAT32, 1) for i, n in enumerate("xyz")]
    msg.point_step, msg.row_step, msg.is_dense = 12, 12 * len(points), True
    msg.data = b"".join(struct.pack("<fff", *p) for p in points)
    return msg


def twist(v, w):
    return Twist(linear=Vector3(v, 0, 0), angular=Vector3(0, 0, w))


def vw(t):
    return (t.linear.x, t.angular.z)


class SafetyFilterNodeletTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.clock = rospy.Publisher("/clock", Clock, queue_size=10)
        cls.status, cls.out = [], []
        cls.cv = threading.Condition()
        status_sub = rospy.Subscriber(
            "safety_status", SafetyStatus, cls.on, callback_args=cls.status
        )
        out_sub = rospy.Subscriber("cmd_vel", Twist, cls.on, callback_args=cls.out)
        cls.cmd = rospy.Publisher("cmd_vel_raw", Twist, queue_size=5)
        cls.odom = rospy.Publisher("odom", Odometry, queue_size=5)
        cls.cloud = rospy.Publisher("velodyne_points", PointCloud2, queue_size=5)
        cls.episode = rospy.Publisher("episode", EpisodeStatus, queue_size=5)
        cls.tf = tf2_ros.StaticTransformBroadcaster()
        t = TransformStamped()
        t.header.frame_id, t.child_frame_id = "odom", "sensor"
        t.transform.translation.z = 1.5
        t.transform.rotation.w = 1.0
        # "mounted": a sensor on base_link, placed by the odometry of the cloud's stamp (no odom
        # -> base_link tf here), so its clouds wait for that odometry
        mount = TransformStamped()
        mount.header.frame_id, mount.child_frame_id = "base_link", "mounted"
        mount.transform.rotation.w = 1.0
        cls.tf.sendTransform([t, mount])
        tick = lambda: cls.set_time(1.0)  # noqa: E731
        wait_connected(
            publishers=(cls.cmd, cls.odom, cls.cloud, cls.episode),
            subscribers=(status_sub, out_sub),
            tick=tick,
        )
        wait_connected(publishers=(cls.clock,), node="/manager", tick=tick)

    @classmethod
    def set_time(cls, t):
        cls.clock.publish(Clock(clock=rospy.Time.from_sec(t)))

    @classmethod
    def on(cls, msg, store):
        with cls.cv:
            store.append(msg)
            cls.cv.notify_all()

    def command(self, v, w=0.0):
        """Sends one command; returns its SafetyStatus and the cmd_vel sent for it. One command
        at a time, each answered by one cmd_vel and then one status, so the n-th of each match."""
        with self.cv:
            n_status, n_out = len(self.status), len(self.out)
        self.cmd.publish(twist(v, w))
        answered = wait_until(
            self.cv,
            lambda: len(self.status) > n_status and len(self.out) > n_out,
            WAIT_S,
        )
        self.assertTrue(answered, f"command ({v}, {w}) not answered")
        with self.cv:
            s, out = self.status[n_status], self.out[n_out]
        same = [
            a == b or (math.isnan(a) and math.isnan(b))
            for a, b in zip(vw(s.requested), (v, w), strict=True)
        ]
        self.assertTrue(all(same), f"status of {vw(s.requested)} for the command ({v}, {w})")
        return s, out

    def inputs(self, t, points):
        """Odometry (hovering at 1.5 m, 1 m/s forward) and a cloud of time t, the clock at t;
        returns once the filter has them: a harmless command is answered at t, not STALE."""
        self.set_time(t)
        self.odom.publish(hover_odometry(t, v_mps=1.0))
        self.cloud.publish(cloud(points, t))
        return self.answered_at(t, lambda s: s.action != SafetyStatus.STALE, "fresh inputs")

    def answered_at(self, t, accept, what):
        """Harmless commands (the clock sent at t again each time) until one is answered at the
        filter's time t or later and `accept`s; returns its status."""
        deadline, s = time.monotonic() + WAIT_S, None
        while time.monotonic() < deadline:
            self.set_time(t)
            s, _ = self.command(*HARMLESS)
            if s.header.stamp >= rospy.Time.from_sec(t) and accept(s):
                return s
            time.sleep(POLL_S)  # poll period
        self.fail(f"no {what} at t = {t}: last {s.action} at {s.header.stamp.to_sec()}")

    def test_1_free_command_passes(self):
        self.inputs(1.0, FREE)
        s, out = self.command(1.0, 0.1)
        self.assertEqual(s.action, SafetyStatus.PASSED)
        self.assertEqual(vw(s.applied), (1.0, 0.1))
        self.assertEqual(vw(out), (1.0, 0.1))

    def test_2_command_into_a_wall_is_changed(self):
        mapped = self.inputs(2.0, WALL)
        # Mapped: the near stop's sweep now has an obstacle in reach (inf while nothing is).
        self.assertTrue(math.isfinite(mapped.min_clearance_m), "the wall is not in the map")
        self.assertLess(mapped.min_clearance_m, WALL_X)
        s, out = self.command(1.0, 0.0)
        self.assertIn(
            s.action,
            (SafetyStatus.MODIFIED, SafetyStatus.STOPPED),
            f"a command into the wall {WALL_X} m ahead: action {s.action}",
        )
        self.assertNotEqual(vw(s.applied), (1.0, 0.0))
        self.assertEqual(vw(out), vw(s.applied), "cmd_vel is not what the status says")
        if s.action == SafetyStatus.MODIFIED:
            # A nearer change (slower or turning) whose manoeuvre keeps the clearance.
            self.assertGreaterEqual(s.min_clearance_m, D_COLL)
        else:
            self.assertEqual(vw(out), (0.0, 0.0))

    def test_3_stale_inputs_stop_the_uav(self):
        # The inputs of t = 2 are 3 s old at 5 (stale after 0.5 s): once the filter's clock reads
        # 5 (a status stamped 5), the next command must be answered STALE with a stop.
        self.answered_at(5.0, lambda s: True, "status")
        s, out = self.command(1.0)
        self.assertEqual(s.action, SafetyStatus.STALE)
        self.assertEqual(vw(s.applied), (0.0, 0.0))
        self.assertEqual(vw(out), (0.0, 0.0))

    def test_4_non_finite_command_is_replaced_by_zero(self):
        # Fresh odometry and cloud (the harmless commands before and after are not STALE): the
        # NaN is the only reason to stop, and the filter says so (STOPPED by the command's
        # validation, not STALE).
        self.inputs(6.0, FREE)
        s, out = self.command(float("nan"))
        self.assertEqual(s.action, SafetyStatus.STOPPED)
        self.assertEqual(vw(s.applied), (0.0, 0.0))
        self.assertEqual(vw(out), (0.0, 0.0))
        after, _ = self.command(*HARMLESS)
        self.assertNotEqual(after.action, SafetyStatus.STALE, "inputs went stale meanwhile")
        self.assertLess(after.header.stamp.to_sec(), 6.5)

    def test_5_a_cloud_of_the_last_episode_is_not_mapped_into_the_next(self):
        # A wall seen at 7.0 by the mounted sensor waits for the odometry of its stamp; a new
        # episode starts at 7.2 (a new world) before that odometry comes. The wall is the old
        # world's: once the odometry places it, it must be neither checked against nor mapped,
        # so with no cloud of the new episode the command is answered STALE (a stop), not
        # changed for a wall 1.5 m ahead.
        self.set_time(7.0)
        self.cloud.publish(cloud(WALL, 7.0, frame="mounted"))
        time.sleep(1.0)  # the cloud before the status (else it is dropped on arrival, as it must)
        self.set_time(7.2)
        status = EpisodeStatus()
        status.header.stamp, status.header.frame_id = rospy.Time.from_sec(7.2), "odom"
        status.step = 0
        self.episode.publish(status)
        time.sleep(1.0)
        self.odom.publish(hover_odometry(7.0, v_mps=1.0))
        time.sleep(1.0)
        self.set_time(7.3)
        s = self.answered_at(7.3, lambda s: True, "status")
        self.assertEqual(s.action, SafetyStatus.STALE, "the last episode's wall was read")
        s, out = self.command(1.0)
        self.assertEqual(s.action, SafetyStatus.STALE, "the last episode's wall was read")
        self.assertEqual(vw(out), (0.0, 0.0))


if __name__ == "__main__":
    rospy.init_node("test_safety_filter_nodelet")
    rostest.rosrun("uav_fusion_nav", "safety_filter_nodelet", SafetyFilterNodeletTest)
