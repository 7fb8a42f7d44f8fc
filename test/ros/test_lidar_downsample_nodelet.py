#!/usr/bin/python3
"""rostest: the lidar_downsample nodelet turns a PointCloud2 into a 128-beam LaserScan."""

import math
import struct
import threading
import time
import unittest

import rospy
import rostest
from sensor_msgs.msg import LaserScan, PointCloud2, PointField


def make_cloud(points, frame="base_link", stamp=None):
    msg = PointCloud2()
    msg.header.frame_id = frame
    msg.header.stamp = stamp or rospy.Time.now()
    msg.height, msg.width = 1, len(points)
    msg.fields = [
        PointField(n, 4 * i, PointField.FLOAT32, 1) for i, n in enumerate("xyz")
    ]
    msg.is_bigendian, msg.point_step = False, 12
    msg.row_step = 12 * len(points)
    msg.is_dense = False
    msg.data = b"".join(struct.pack("<fff", *p) for p in points)
    return msg


class LidarDownsampleNodeletTest(unittest.TestCase):
    def setUp(self):
        self.scans = []
        self.cv = threading.Condition()
        self.sub = rospy.Subscriber("scan_128", LaserScan, self.on_scan)
        self.pub = rospy.Publisher("velodyne_points", PointCloud2, queue_size=1)
        deadline = rospy.Time.now() + rospy.Duration(20)
        while (
            self.pub.get_num_connections() == 0 or self.sub.get_num_connections() == 0
        ):
            self.assertLess(rospy.Time.now(), deadline, "nodelet never connected")
            rospy.sleep(0.05)

    def on_scan(self, msg):
        with self.cv:
            self.scans.append(msg)
            self.cv.notify_all()

    def publish_and_wait(self, cloud):
        with self.cv:
            n = len(self.scans)
        self.pub.publish(cloud)
        with self.cv:
            self.cv.wait_for(lambda: len(self.scans) > n, timeout=10.0)
            self.assertGreater(len(self.scans), n, "no scan_128 received")
            return self.scans[-1]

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

    def test_malformed_cloud_is_dropped_and_node_survives(self):
        bad = make_cloud([(1.0, 0.0, 0.0)] * 4)
        bad.data = bad.data[:20]  # truncated payload
        with self.cv:
            n = len(self.scans)
        self.pub.publish(bad)
        rospy.sleep(0.5)
        with self.cv:
            self.assertEqual(len(self.scans), n, "a malformed cloud produced a scan")
        scan = self.publish_and_wait(make_cloud([(-4.0, -0.01, 0.0)]))
        self.assertAlmostEqual(scan.ranges[0], 4.0, delta=0.05)

    def assert_dropped_then_alive(self, bad):
        with self.cv:
            n = len(self.scans)
        self.pub.publish(bad)
        time.sleep(0.5)
        with self.cv:
            self.assertEqual(len(self.scans), n, "a malformed cloud produced a scan")
        scan = self.publish_and_wait(make_cloud([(0.0, -5.0, 0.0)]))
        self.assertAlmostEqual(scan.ranges[32], 5.0, delta=0.05)  # -y is bin 32

    def test_cloud_without_xyz_fields_is_dropped(self):
        bad = make_cloud([(1.0, 0.0, 0.0)] * 3)
        bad.fields = [
            PointField("a", 0, PointField.FLOAT32, 1),
            PointField("b", 4, PointField.FLOAT32, 1),
            PointField("c", 8, PointField.FLOAT32, 1),
        ]
        self.assert_dropped_then_alive(bad)

    def test_cloud_with_wrong_point_step_is_dropped(self):
        bad = make_cloud([(1.0, 0.0, 0.0)] * 3)
        bad.point_step = 16  # says 16 bytes a point, carries 12
        self.assert_dropped_then_alive(bad)

    def test_empty_cloud_reads_max_range_everywhere(self):
        scan = self.publish_and_wait(make_cloud([]))
        self.assertEqual(len(scan.ranges), 128)
        self.assertTrue(all(r == scan.range_max for r in scan.ranges))

    def test_all_nan_cloud_gives_a_finite_scan(self):
        nan = float("nan")
        scan = self.publish_and_wait(make_cloud([(nan, nan, nan)] * 10))
        self.assertTrue(all(math.isfinite(r) for r in scan.ranges))


if __name__ == "__main__":
    rospy.init_node("test_lidar_downsample_nodelet")
    rostest.rosrun(
        "uav_fusion_nav", "lidar_downsample_nodelet", LidarDownsampleNodeletTest
    )
