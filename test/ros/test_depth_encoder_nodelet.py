#!/usr/bin/python3
"""rostest: the depth_encoder nodelet encodes 32FC1 and 16UC1 images and drops bad ones."""

import json
import threading
import unittest

import numpy as np
import rospy
import rostest
import torch
from sensor_msgs.msg import Image
from uav_fusion_nav.msg import DepthFeatures

from rostest_helpers import wait_connected


def image(depth, encoding="32FC1", stamp=1.0):
    msg = Image()
    msg.header.stamp = rospy.Time.from_sec(stamp)
    msg.header.frame_id = "camera_depth_optical_frame"
    msg.height, msg.width = depth.shape
    msg.encoding = encoding
    msg.is_bigendian = False
    msg.step = depth.shape[1] * depth.dtype.itemsize
    msg.data = depth.tobytes()
    return msg


class DepthEncoderNodeletTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.features = []
        cls.cv = threading.Condition()
        sub = rospy.Subscriber("depth_features", DepthFeatures, cls.on_features)
        cls.pub = rospy.Publisher("camera/depth/image_rect_raw", Image, queue_size=5)
        # Both directions: the nodelet hears the images and the test its features.
        wait_connected(publishers=(cls.pub,), subscribers=(sub,))
        model_dir = rospy.get_param("~model_dir")
        cls.encoder = torch.jit.load(f"{model_dir}/depth_encoder.pt")
        cls.model_id = json.loads(open(f"{model_dir}/manifest.json").read())["model_id"]

    @classmethod
    def on_features(cls, msg):
        with cls.cv:
            cls.features.append(msg)
            cls.cv.notify_all()

    def publish(self, msg, expect=True):
        with self.cv:
            n = len(self.features)
        self.pub.publish(msg)
        with self.cv:
            got = self.cv.wait_for(
                lambda: len(self.features) > n, timeout=3.0 if expect else 0.7
            )
        self.assertEqual(got, expect)
        return self.features[-1] if got else None

    def expected(self, value):
        """Features of a constant stack (every pixel ``value`` after normalisation)."""
        with torch.no_grad():
            return self.encoder(torch.full((1, 4, 64, 64), value))[0].numpy()

    def test_1_metres_image_gives_the_cnn_features_of_its_stack(self):
        f = self.publish(image(np.full((64, 96), 4.0, np.float32), stamp=1.0))
        self.assertEqual(f.model_id, self.model_id)
        self.assertEqual(f.frames_valid, 1)  # the first frame fills the stack
        self.assertEqual(f.header.stamp, rospy.Time.from_sec(1.0))
        np.testing.assert_allclose(f.features, self.expected(0.4), atol=1e-4)

    def test_2_millimetres_equal_metres(self):
        depth_m = np.full((64, 96), 2.5, np.float32)
        a = self.publish(image(depth_m, stamp=2.0))
        b = self.publish(image((depth_m * 1000).astype(np.uint16), "16UC1", stamp=2.4))
        self.assertGreaterEqual(b.frames_valid, 2)
        c = self.publish(image(depth_m, stamp=2.8))
        # After enough equal frames the stack is constant: mm and m inputs gave the same frames.
        for _ in range(3):
            c = self.publish(image(depth_m, stamp=3.0))
        d = self.publish(image((depth_m * 1000).astype(np.uint16), "16UC1", stamp=3.2))
        np.testing.assert_allclose(c.features, d.features, atol=1e-5)
        self.assertIsNotNone(a)

    def test_3_bad_images_are_dropped_and_the_nodelet_survives(self):
        rgb = np.zeros((64, 96, 3), np.uint8)
        bad = image(rgb.reshape(64, 288), "rgb8")
        bad.width, bad.step = 96, 288
        self.publish(bad, expect=False)
        short = image(np.ones((64, 96), np.float32))
        short.data = short.data[:100]  # truncated payload
        self.publish(short, expect=False)
        self.assertIsNotNone(
            self.publish(image(np.ones((64, 96), np.float32), stamp=9.0))
        )


if __name__ == "__main__":
    rospy.init_node("test_depth_encoder_nodelet")
    rostest.rosrun("uav_fusion_nav", "depth_encoder_nodelet", DepthEncoderNodeletTest)
