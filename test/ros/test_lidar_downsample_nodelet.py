#!/usr/bin/python3
"""rostest: the lidar_downsample nodelet turns a PointCloud2 into a 128-beam LaserScan.

Each cloud carries a stamp of its own and each check reads the scan of that stamp. A dropped cloud
is proven dropped by the nodelet's own count on /diagnostics (its cause), then by the scan of the
next good cloud arriving with no scan of the bad cloud's stamp before it (one connection, in
order). A cloud in a LiDAR frame is placed through tf (a static mount off the body centre).
"""

import itertools
import math
import struct
import threading
import unittest

import rospy
import rostest
import tf2_ros
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import TransformStamped
from sensor_msgs.msg import LaserScan, PointCloud2, PointField

from rostest_helpers import wait_connected, wait_until

WAIT_S = 20.0  # s of wall time: the bound on any one wait
BINS, MAX_RANGE, Z_BAND = 128, 10.0, (-0.5, 0.5)  # the launch file's and the defaults
CLOUD = "/velodyne_points"
# base_link -> lidar: 0.5 m ahead, 1.0 m to the right, 0.3 m up, turned 90 deg to the left.
MOUNT_XYZ, MOUNT_YAW = (0.5, -1.0, 0.3), math.pi / 2
_stamps = itertools.count(1)


def fresh_stamp():
    """A stamp no other cloud of this test has."""
    return rospy.Time(1000 + next(_stamps), 0)


def make_cloud(points, frame="base_link", stamp=None):
    msg = PointCloud2()
    msg.header.frame_id = frame
    msg.header.stamp = stamp or fresh_stamp()
    msg.height, msg.width = 1, len(points)
    msg.fields = [PointField(n, 4 * i, PointField.FLOAT32, 1) for i, n in enumerate("xyz")]
    msg.is_bigendian, msg.point_step = False, 12
    msg.row_step = 12 * len(points)
    msg.is_dense = False
    msg.data = b"".join(struct.pack("<fff", *p) for p in points)
    return msg


def bin_of(x, y):
    """Bin of the direction (x, y): bin 0 starts at -pi, counter-clockwise."""
    a = (math.atan2(y, x) + math.pi) % (2 * math.pi)
    return min(int(a / (2 * math.pi / BINS)), BINS - 1)


def expected_scan(points):
    """Ranges of points already in base_link: the band and range limits, min per bin."""
    ranges = [MAX_RANGE] * BINS
    for x, y, z in points:
        r = math.hypot(x, y)
        if Z_BAND[0] <= z <= Z_BAND[1] and 0.1 <= r <= MAX_RANGE:
            ranges[bin_of(x, y)] = min(ranges[bin_of(x, y)], r)
    return ranges


class LidarDownsampleNodeletTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.scans = []  # every scan received
        cls.diag = []  # (stamp, values) of each lidar_downsample status on /diagnostics
        cls.cv = threading.Condition()
        sub = rospy.Subscriber("scan_128", LaserScan, cls.on_scan)
        rospy.Subscriber("/diagnostics", DiagnosticArray, cls.on_diagnostics)
        cls.pub = rospy.Publisher("velodyne_points", PointCloud2, queue_size=1)
        cls.tf = tf2_ros.StaticTransformBroadcaster()
        wait_connected(publishers=(cls.pub,), subscribers=(sub,))

    @classmethod
    def on_scan(cls, msg):
        with cls.cv:
            cls.scans.append(msg)
            cls.cv.notify_all()

    @classmethod
    def on_diagnostics(cls, msg):
        with cls.cv:
            for s in msg.status:
                if "lidar_downsample" in s.name:
                    values = {kv.key: kv.value for kv in s.values}
                    cls.diag.append((msg.header.stamp, values))
            cls.cv.notify_all()

    def scan_of(self, stamp):
        with self.cv:
            return next((s for s in self.scans if s.header.stamp == stamp), None)

    def publish_and_wait(self, cloud):
        """Publishes `cloud` and returns the scan of its stamp."""
        stamp = cloud.header.stamp
        self.pub.publish(cloud)
        scan = wait_until(self.cv, lambda: self.scan_of(stamp), WAIT_S)
        self.assertIsNotNone(scan, f"no scan_128 of the stamp {stamp.to_sec()}")
        return scan

    def dropped(self, cause):
        """The nodelet's latest count of clouds dropped for `cause` (0 before any)."""
        with self.cv:
            values = self.diag[-1][1] if self.diag else {}
            return int(values.get(f"{CLOUD}: dropped ({cause})", 0))

    def assert_dropped_then_alive(self, bad, cause, good_point, good_bin):
        # A status made after this point tells how many were dropped before the bad cloud.
        since = rospy.Time.now()
        fresh = wait_until(self.cv, lambda: self.diag and self.diag[-1][0] > since, WAIT_S)
        self.assertTrue(fresh, "no /diagnostics status of lidar_downsample")
        before = self.dropped(cause)
        bad.header.stamp = fresh_stamp()
        self.pub.publish(bad)
        counted = wait_until(self.cv, lambda: self.dropped(cause) > before, WAIT_S)
        self.assertTrue(counted, f"the bad cloud was not counted as dropped ({cause})")
        # Alive: the next good cloud gets its scan, and no scan of the bad one came before it.
        scan = self.publish_and_wait(make_cloud([good_point]))
        self.assertIsNone(self.scan_of(bad.header.stamp), "a malformed cloud produced a scan")
        self.assertAlmostEqual(scan.ranges[good_bin], math.hypot(*good_point[:2]), delta=0.05)

    def test_obstacle_ahead_and_left(self):
        nan = float("nan")
        stamp = rospy.Time(1234, 5678)
        cloud = make_cloud(
            [(3.0, 0.01, 0.0), (0.01, 2.0, 0.1), (nan, 1.0, 0.0), (1.0, 1.0, 5.0)],
            stamp=stamp,
        )
        scan = self.publish_and_wait(cloud)
        self.assertEqual(len(scan.ranges), 128)
        self.assertEqual(scan.header.stamp, stamp)
        self.assertEqual(scan.header.frame_id, "base_link")
        self.assertAlmostEqual(scan.angle_increment, 2 * math.pi / 128, places=5)
        ahead = scan.ranges[64]  # bin 64 starts at azimuth 0 (bin 0 starts at -pi)
        self.assertAlmostEqual(ahead, 3.0, delta=0.05)
        self.assertAlmostEqual(scan.ranges[95], 2.0, delta=0.05)
        others = [r for i, r in enumerate(scan.ranges) if i not in (64, 95)]
        self.assertTrue(all(r == scan.range_max for r in others))
        self.assertAlmostEqual(scan.range_max, 10.0)

    def test_cloud_in_a_lidar_frame_is_placed_through_tf(self):
        t = TransformStamped()
        t.header.stamp = rospy.Time.now()
        t.header.frame_id, t.child_frame_id = "base_link", "lidar"
        t.transform.translation.x, t.transform.translation.y = MOUNT_XYZ[:2]
        t.transform.translation.z = MOUNT_XYZ[2]
        t.transform.rotation.z = math.sin(MOUNT_YAW / 2)
        t.transform.rotation.w = math.cos(MOUNT_YAW / 2)
        self.tf.sendTransform(t)
        # In the LiDAR frame: ahead, to the left, one in its band but 0.7 m above the body and
        # one below its band but within the body's. In base_link each is elsewhere.
        points = [(2.0, 0.0, 0.0), (0.0, 3.0, 0.0), (1.7, 0.3, 0.4), (-1.0, -2.0, -0.7)]
        c, s = math.cos(MOUNT_YAW), math.sin(MOUNT_YAW)
        placed = [
            (
                x * c - y * s + MOUNT_XYZ[0],
                x * s + y * c + MOUNT_XYZ[1],
                z + MOUNT_XYZ[2],
            )
            for x, y, z in points
        ]
        expected = expected_scan(placed)
        hit = [i for i, r in enumerate(expected) if r < MAX_RANGE]
        self.assertEqual(len(hit), 3)  # the point 0.7 m up is out of the body's band
        # Binned in their own frame they would read otherwise: tf must make the difference.
        self.assertNotEqual(expected, expected_scan(points))
        # Until the nodelet has the mount, a cloud in "lidar" is dropped (no_transform): send
        # one with a new stamp each round until one is answered.
        sent = []

        def answered():
            return next((self.scan_of(st) for st in sent if self.scan_of(st)), None)

        def send():
            sent.append(fresh_stamp())
            self.pub.publish(make_cloud(points, frame="lidar", stamp=sent[-1]))

        scan = wait_until(self.cv, answered, WAIT_S, tick=send, tick_period_s=0.2)
        self.assertIsNotNone(scan, f"no scan of a cloud in 'lidar' ({len(sent)} sent)")
        self.assertEqual(scan.header.frame_id, "base_link")
        for i, (r, e) in enumerate(zip(scan.ranges, expected, strict=True)):
            if e == MAX_RANGE:
                self.assertEqual(r, scan.range_max, f"bin {i}")
            else:
                self.assertAlmostEqual(r, e, delta=0.01, msg=f"bin {i}")

    def test_malformed_cloud_is_dropped_and_node_survives(self):
        bad = make_cloud([(1.0, 0.0, 0.0)] * 4)
        bad.data = bad.data[:20]  # truncated payload
        self.assert_dropped_then_alive(bad, "size", (-4.0, -0.01, 0.0), 0)

    def test_cloud_without_xyz_fields_is_dropped(self):
        bad = make_cloud([(1.0, 0.0, 0.0)] * 3)
        bad.fields = [
            PointField("a", 0, PointField.FLOAT32, 1),
            PointField("b", 4, PointField.FLOAT32, 1),
            PointField("c", 8, PointField.FLOAT32, 1),
        ]
        self.assert_dropped_then_alive(bad, "missing_field", (0.0, -5.0, 0.0), 32)  # -y

    def test_cloud_with_wrong_point_step_is_dropped(self):
        bad = make_cloud([(1.0, 0.0, 0.0)] * 3)
        bad.point_step = 16  # says 16 bytes a point, carries 12
        self.assert_dropped_then_alive(bad, "layout", (0.0, -5.0, 0.0), 32)

    def test_empty_cloud_reads_max_range_everywhere(self):
        scan = self.publish_and_wait(make_cloud([]))
        self.assertEqual(len(scan.ranges), 128)
        self.assertTrue(all(r == scan.range_max for r in scan.ranges))

    def test_all_nan_cloud_reads_max_range_everywhere(self):
        nan = float("nan")
        scan = self.publish_and_wait(make_cloud([(nan, nan, nan)] * 10))
        self.assertEqual(len(scan.ranges), 128)
        self.assertAlmostEqual(scan.range_max, MAX_RANGE)
        self.assertEqual([i for i, r in enumerate(scan.ranges) if r != scan.range_max], [])


if __name__ == "__main__":
    rospy.init_node("test_lidar_downsample_nodelet")
    rostest.rosrun("uav_fusion_nav", "lidar_downsample_nodelet", LidarDownsampleNodeletTest)
