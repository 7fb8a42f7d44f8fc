#!/usr/bin/python3
"""rostest: the depth_encoder nodelet encodes 32FC1 and 16UC1 images, drops bad ones and starts a
new frame stack at each episode start.

Every image carries a stamp of its own and each check reads the features of that stamp. A dropped
image is seen dropped for its cause on /diagnostics (period 0.2 s in the launch), then proven to
have no features by the features of the next good image arriving with none of its stamp before
them (one connection, in order). Where the order of an image and its EpisodeStatus (two topics)
matters, the test waits for the first to be counted received on /diagnostics before sending the
second: the nodelet's status is made on its own callback queue, after the message's callback.

Two encoders run: `depth_encoder` on its own (a step-0 EpisodeStatus resets the stack for the
next image, or redoes the image of its stamp that came before it) and `sync/depth_encoder` with
episode_sync (each image waits for the EpisodeStatus of its stamp, as behind the simulator),
both with frame_spacing_s 0 (each image one frame), and `spaced/depth_encoder` with the default
spacing, the manifest's decision period: from a 30 Hz stream its stack holds the frames 0.4 s apart.
"""

import json
import threading
import unittest

import numpy as np
import rospy
import rostest
import torch
from diagnostic_msgs.msg import DiagnosticArray
from sensor_msgs.msg import Image
from uav_fusion_nav.msg import DepthFeatures, EpisodeStatus

from rostest_helpers import wait_connected, wait_until

WAIT_S = 20.0  # s of wall time: the bound on any one wait
IMAGE = "camera/depth/image_rect_raw"
A_M, B_M = 4.0, 1.0  # two constant depth frames, metres (max range 10 m: 0.4 and 0.1)
# The features of a fresh stack differ from those of a stack of older frames by more than this.
DIFFERENT = 1e-2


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


def frame(metres, stamp):
    return image(np.full((64, 96), metres, np.float32), stamp=stamp)


def status(stamp, step):
    msg = EpisodeStatus(scenario="test", step=step, outcome=EpisodeStatus.RUNNING)
    msg.header.stamp = rospy.Time.from_sec(stamp)
    msg.header.frame_id = "odom"
    return msg


class Encoder:
    """One depth_encoder under test: its topics (in namespace `ns`), its features, its status."""

    def __init__(self, ns, cv):
        self.ns, self.cv = ns, cv
        self.name = f"{ns}/depth_encoder" if ns else "depth_encoder"  # its /diagnostics name
        self.features = []  # every DepthFeatures, in order
        self.diag = {}  # its newest /diagnostics values
        self.sub = rospy.Subscriber(self.topic("depth_features"), DepthFeatures, self.on)
        self.image = rospy.Publisher(self.topic(IMAGE), Image, queue_size=5)
        self.episode = rospy.Publisher(self.topic("episode"), EpisodeStatus, queue_size=5)

    def topic(self, name):
        return f"/{self.ns}/{name}" if self.ns else f"/{name}"

    def on(self, msg):
        with self.cv:
            self.features.append(msg)
            self.cv.notify_all()

    def of(self, stamp):
        """Every features message of `stamp` (a rospy.Time, or seconds as given to image()), in
        order."""
        t = stamp if isinstance(stamp, rospy.Time) else rospy.Time.from_sec(stamp)
        with self.cv:
            return [f for f in self.features if f.header.stamp == t]

    def count(self, key):
        with self.cv:
            return int(self.diag.get(key, 0))


class DepthEncoderNodeletTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.cv = threading.Condition()
        cls.enc = Encoder("", cls.cv)
        cls.sync = Encoder("sync", cls.cv)
        cls.spaced = Encoder("spaced", cls.cv)
        cls.by_name = {e.name: e for e in (cls.enc, cls.sync, cls.spaced)}
        rospy.Subscriber("/diagnostics", DiagnosticArray, cls.on_diagnostics)
        # Both directions: each nodelet hears the images and statuses and the test its features.
        wait_connected(
            publishers=[p for e in (cls.enc, cls.sync, cls.spaced) for p in (e.image, e.episode)],
            subscribers=(cls.enc.sub, cls.sync.sub, cls.spaced.sub),
        )
        model_dir = rospy.get_param("~model_dir")
        cls.encoder = torch.jit.load(f"{model_dir}/depth_encoder.pt")
        cls.model_id = json.loads(open(f"{model_dir}/manifest.json").read())["model_id"]

    @classmethod
    def on_diagnostics(cls, msg):
        with cls.cv:
            for s in msg.status:
                e = cls.by_name.get(s.name.split(":", 1)[0])
                if e:
                    e.diag = {kv.key: kv.value for kv in s.values}
            cls.cv.notify_all()

    # ---- helpers ---------------------------------------------------------------------------
    def publish(self, msg, enc=None):
        """Publishes the image `msg` and returns the features of its stamp."""
        enc = enc or self.enc
        stamp = msg.header.stamp
        enc.image.publish(msg)
        got = wait_until(self.cv, lambda: enc.of(stamp), WAIT_S)
        self.assertTrue(got, f"{enc.name}: no depth_features of the stamp {stamp.to_sec()}")
        return got[0]

    def send_counted(self, enc, pub, msg, topic):
        """Publishes `msg` on `pub` and waits until `enc` reports it received on `topic`."""
        key = f"{enc.topic(topic)}: received"
        before = enc.count(key)
        pub.publish(msg)
        counted = wait_until(self.cv, lambda: enc.count(key) > before, WAIT_S)
        self.assertTrue(counted, f"{enc.name}: {enc.topic(topic)} not counted received")

    def sync_frame(self, metres, stamp, step):
        """One sim frame for the episode_sync encoder: its status, then its image."""
        self.sync.episode.publish(status(stamp, step))
        return self.publish(frame(metres, stamp), self.sync)

    def expected(self, value):
        """Features of a constant stack (every pixel ``value`` after normalisation): those of a
        fresh stack fed one frame (test_1: the first-ever output)."""
        with torch.no_grad():
            return self.encoder(torch.full((1, 4, 64, 64), value))[0].numpy()

    def assert_fresh(self, f, frames_valid=1):
        """`f` is what a new stack gives for the frame A (of `frames_valid` frames, all A)."""
        self.assertEqual(f.frames_valid, frames_valid)
        np.testing.assert_allclose(f.features, self.expected(A_M / 10), atol=1e-4)

    def assert_not_fresh(self, f):
        """`f` was made on a stack of older frames (B) and A: not what a new stack gives."""
        self.assertEqual(f.frames_valid, 4)
        diff = np.abs(np.asarray(f.features) - self.expected(A_M / 10)).max()
        self.assertGreater(diff, DIFFERENT, "an un-reset stack gave a fresh stack's features")

    def assert_dropped(self, bad, cause, stamp):
        key = f"/{IMAGE}: dropped ({cause})"
        before = self.enc.count(key)
        bad.header.stamp = rospy.Time.from_sec(stamp)
        self.enc.image.publish(bad)
        counted = wait_until(self.cv, lambda: self.enc.count(key) > before, WAIT_S)
        self.assertTrue(counted, f"the bad image was not counted as dropped ({cause})")

    # ---- encoding ----------------------------------------------------------------------------
    def test_1_metres_image_gives_the_cnn_features_of_its_stack(self):
        f = self.publish(frame(A_M, 1.0))
        self.assertEqual(f.model_id, self.model_id)
        self.assertEqual(f.frames_valid, 1)  # the first frame fills the stack
        self.assertEqual(f.header.stamp, rospy.Time.from_sec(1.0))
        np.testing.assert_allclose(f.features, self.expected(A_M / 10), atol=1e-4)

    def test_2_millimetres_equal_metres(self):
        depth_m = np.full((64, 96), 2.5, np.float32)
        depth_mm = (depth_m * 1000).astype(np.uint16)
        self.publish(image(depth_m, stamp=2.0))
        b = self.publish(image(depth_mm, "16UC1", stamp=2.4))
        self.assertGreaterEqual(b.frames_valid, 2)
        # After four equal frames the stack is constant: mm and m inputs gave the same frames.
        for t in (2.8, 3.0, 3.05):
            c = self.publish(image(depth_m, stamp=t))
        d = self.publish(image(depth_mm, "16UC1", stamp=3.2))
        self.assertEqual((c.frames_valid, d.frames_valid), (4, 4))
        np.testing.assert_allclose(c.features, d.features, atol=1e-5)

    def test_3_bad_images_are_dropped_and_the_nodelet_survives(self):
        rgb = np.zeros((64, 96, 3), np.uint8)
        bad = image(rgb.reshape(64, 288), "rgb8")
        bad.width, bad.step = 96, 288
        self.assert_dropped(bad, "encoding", 8.0)
        short = image(np.ones((64, 96), np.float32))
        short.data = short.data[:100]  # truncated payload
        self.assert_dropped(short, "size", 8.5)
        # Alive: the next good image has its features, and no bad one had any before them.
        self.publish(image(np.ones((64, 96), np.float32), stamp=9.0))
        self.assertEqual((self.enc.of(8.0), self.enc.of(8.5)), ([], []))

    # ---- the frame stack at episode start ----------------------------------------------------
    def test_4_a_step_0_status_starts_a_new_stack_for_the_next_image(self):
        for t in (10.0, 10.1, 10.2):
            self.publish(frame(B_M, t))
        # A status of a later step (here of the image's own stamp) keeps the stack: the control.
        self.send_counted(self.enc, self.enc.episode, status(10.3, 7), "episode")
        self.assert_not_fresh(self.publish(frame(A_M, 10.3)))
        # A step-0 status with no image of its stamp yet: the next image starts a new stack.
        self.send_counted(self.enc, self.enc.episode, status(10.4, 0), "episode")
        self.assert_fresh(self.publish(frame(A_M, 10.4)))
        self.assert_fresh(self.publish(frame(A_M, 10.5)), frames_valid=2)  # it goes on from there
        self.assertEqual(len(self.enc.of(10.4)), 1)  # encoded once

    def test_5_a_step_0_status_after_its_image_redoes_the_image_on_a_new_stack(self):
        for t in (11.0, 11.1, 11.2):
            self.publish(frame(B_M, t))
        first = self.publish(frame(A_M, 11.3))
        self.assert_not_fresh(first)  # before its status, on the stack of the last episode
        self.enc.episode.publish(status(11.3, 0))
        again = wait_until(self.cv, lambda: self.enc.of(11.3)[1:], WAIT_S)
        self.assertTrue(again, "no second depth_features of the episode's first image")
        self.assert_fresh(again[0])

    def test_6_episode_sync_an_image_before_its_status_waits_for_it(self):
        for k, t in enumerate((20.0, 20.1, 20.2)):
            self.sync_frame(B_M, t, k + 1)
        self.assert_not_fresh(self.sync_frame(A_M, 20.3, 4))  # a later step: the control
        for k, t in enumerate((20.4, 20.5, 20.6, 20.7)):
            self.sync_frame(B_M, t, k + 5)
        # The first image of an episode comes (and is received) before its step-0 status.
        self.send_counted(self.sync, self.sync.image, frame(A_M, 20.8), IMAGE)
        self.sync.episode.publish(status(20.8, 0))
        got = wait_until(self.cv, lambda: self.sync.of(20.8), WAIT_S)
        self.assertTrue(got, "no depth_features once the image's status came")
        self.assert_fresh(got[0])
        # Once the next frame's features are in: the image was encoded once, on the new stack.
        self.assert_fresh(self.sync_frame(A_M, 20.9, 1), frames_valid=2)
        self.assertEqual(len(self.sync.of(20.8)), 1)

    def test_6b_episode_sync_an_image_before_a_later_steps_status_joins_the_stack_once(self):
        # Encoded once its status says the episode goes on, on the running stack: the same
        # features as the control, the same frames with each status first, and only once.
        for k, t in enumerate((22.0, 22.1, 22.2)):
            self.sync_frame(B_M, t, k + 1)
        self.send_counted(self.sync, self.sync.image, frame(A_M, 22.3), IMAGE)
        self.assertEqual(self.sync.of(22.3), [], "features sent before their image's status")
        self.sync.episode.publish(status(22.3, 4))
        got = wait_until(self.cv, lambda: self.sync.of(22.3), WAIT_S)
        self.assertTrue(got, "no depth_features once the image's status came")
        for k, t in enumerate((22.4, 22.5, 22.6)):
            self.sync_frame(B_M, t, k + 5)
        control = self.sync_frame(A_M, 22.7, 8)
        self.assert_not_fresh(got[0])
        np.testing.assert_allclose(got[0].features, control.features, atol=1e-6)
        self.assertEqual(len(self.sync.of(22.3)), 1)

    def test_7_episode_sync_a_status_before_its_image(self):
        for k, t in enumerate((21.0, 21.1, 21.2, 21.3)):
            self.sync_frame(B_M, t, k + 2)
        self.send_counted(self.sync, self.sync.episode, status(21.4, 0), "episode")
        self.assert_fresh(self.publish(frame(A_M, 21.4), self.sync))
        self.assert_fresh(self.sync_frame(A_M, 21.5, 1), frames_valid=2)
        self.assertEqual(len(self.sync.of(21.4)), 1)

    # ---- frames at the trained spacing -------------------------------------------------------
    def test_8_a_30hz_stream_is_stacked_one_decision_period_apart(self):
        depth_m = [0.5 + 0.2 * k for k in range(41)]  # frame k: constant, distinct
        for k, d in enumerate(depth_m):
            f = self.publish(frame(d, 30.0 + k / 30.0), self.spaced)
        # The newest (k = 40) and those 0.4, 0.8 and 1.2 s (12 frames each) before it, oldest first.
        spaced = [depth_m[k] / 10 for k in (4, 16, 28, 40)]
        consecutive = [depth_m[k] / 10 for k in (37, 38, 39, 40)]

        def features(values):  # of a stack of constant frames
            with torch.no_grad():
                x = torch.tensor(values).view(1, 4, 1, 1).expand(1, 4, 64, 64).contiguous()
                return self.encoder(x)[0].numpy()

        want, per_image = features(spaced), features(consecutive)
        self.assertEqual(f.frames_valid, 4)
        np.testing.assert_allclose(f.features, want, atol=1e-4)
        self.assertGreater(
            np.abs(want - per_image).max(), DIFFERENT
        )  # the test can tell them apart
        # An image older than the newest is dropped (out_of_order); the stack is unchanged.
        key = f"/spaced/{IMAGE}: dropped (out_of_order)"
        before = self.spaced.count(key)
        self.spaced.image.publish(frame(9.0, 30.0 + 39.5 / 30.0))
        counted = wait_until(self.cv, lambda: self.spaced.count(key) > before, WAIT_S)
        self.assertTrue(counted, "an out-of-order image was not dropped")
        self.assertEqual(self.spaced.of(30.0 + 39.5 / 30.0), [])


if __name__ == "__main__":
    rospy.init_node("test_depth_encoder_nodelet")
    rostest.rosrun("uav_fusion_nav", "depth_encoder_nodelet", DepthEncoderNodeletTest)
