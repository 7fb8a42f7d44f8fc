#!/usr/bin/python3
"""rostest: the sim nodelet publishes what it promises and steps in lockstep like the core.

The graph runs on sim time (/use_sim_time) and the sim only advances when commanded, so every wait
here is on the wall clock (time.sleep / Condition timeouts), never rospy.sleep.
"""

import os
import subprocess
import threading
import time
import unittest

import numpy as np
import rospy
import rostest
import tf2_ros
import uav_fusion_nav_sim as core
from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import CameraInfo, Image, PointCloud2
from uav_fusion_nav.msg import EpisodeStatus
from uav_fusion_nav.srv import ResetEpisode

TOPICS = {
    "velodyne_points": PointCloud2,
    "camera/depth/image_rect_raw": Image,
    "camera/depth/camera_info": CameraInfo,
    "odom": Odometry,
    "goal": PoseStamped,
    "episode": EpisodeStatus,
    "/clock": Clock,
}


class SimNodeletTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.latest = {}
        cls.counts = {}
        cls.statuses = []  # every EpisodeStatus, in order
        cls.cloud_stamps = []  # stamps of every velodyne_points message
        cls.cv = threading.Condition()
        cls.subs = [
            rospy.Subscriber(t, k, cls.on_msg, callback_args=t)
            for t, k in TOPICS.items()
        ]
        cls.cmd = rospy.Publisher("cmd_vel", Twist, queue_size=1)
        rospy.wait_for_service("reset_episode", timeout=30)
        cls.reset_srv = rospy.ServiceProxy("reset_episode", ResetEpisode)
        cls.tf_buffer = tf2_ros.Buffer()
        cls.tf_listener = tf2_ros.TransformListener(cls.tf_buffer)
        deadline = time.monotonic() + 30
        while cls.cmd.get_num_connections() == 0 and time.monotonic() < deadline:
            time.sleep(0.05)

    @classmethod
    def on_msg(cls, msg, topic):
        with cls.cv:
            cls.latest[topic] = msg
            cls.counts[topic] = cls.counts.get(topic, 0) + 1
            if topic == "episode":
                cls.statuses.append(msg)
            if topic == "velodyne_points":
                cls.cloud_stamps.append(msg.header.stamp)
            cls.cv.notify_all()

    def wait_for(self, pred, timeout=10.0, what="condition"):
        with self.cv:
            ok = self.cv.wait_for(pred, timeout=timeout)
        self.assertTrue(ok, f"timed out waiting for {what}")

    def reset(self, scenario="", seed=3, index=0):
        with self.cv:
            n = len(self.statuses)
        res = self.reset_srv(scenario, seed, index)
        # the reset's own status, not an earlier step-0 status of the same index
        self.wait_for(
            lambda: len(self.statuses) > n
            and self.latest["episode"].step == 0
            and self.latest["episode"].episode_index == index,
            what="reset status",
        )
        return res

    def step(self, v, w):
        """Sends one command and waits until the episode status shows the next step."""
        with self.cv:
            before = self.statuses[-1].step
            n = len(self.statuses)
        self.cmd.publish(Twist(linear=_vec(v, 0, 0), angular=_vec(0, 0, w)))
        self.wait_for(lambda: len(self.statuses) > n, what="a step after cmd_vel")
        with self.cv:
            status = self.statuses[
                n
            ]  # (a finished episode's reset status may follow it)
        self.assertEqual(status.step, before + 1)
        return status

    def test_1_topics_types_frames_encodings_stamps(self):
        self.reset()
        self.wait_for(
            lambda: all(t in self.latest for t in TOPICS),
            timeout=15,
            what="every topic",
        )
        cloud = self.latest["velodyne_points"]
        self.assertEqual(cloud.header.frame_id, "velodyne")
        self.assertEqual(
            [f.name for f in cloud.fields], ["x", "y", "z", "intensity", "ring"]
        )
        self.assertGreater(cloud.width, 100)
        img = self.latest["camera/depth/image_rect_raw"]
        self.assertEqual(img.encoding, "32FC1")
        self.assertEqual(img.header.frame_id, "camera_depth_optical_frame")
        info = self.latest["camera/depth/camera_info"]
        self.assertEqual((info.width, info.height), (img.width, img.height))
        depth = np.frombuffer(img.data, dtype=np.float32).reshape(img.height, img.width)
        self.assertTrue(np.all(np.isfinite(depth)))
        self.assertTrue(np.all((depth == 0) | ((depth >= 0.3) & (depth <= 10.0))))
        odom = self.latest["odom"]
        self.assertEqual(
            (odom.header.frame_id, odom.child_frame_id), ("odom", "base_link")
        )
        # All data of one step carries the sim clock's stamp (topics arrive on separate
        # connections: wait until the reset's messages have all arrived, then compare).
        step_topics = (
            "velodyne_points",
            "camera/depth/image_rect_raw",
            "odom",
            "episode",
        )
        self.wait_for(
            lambda: len({self.latest[t].header.stamp for t in step_topics}) == 1,
            timeout=5,
            what="one step's messages",
        )
        stamp = self.latest["/clock"].clock
        for t in step_topics:
            self.assertEqual(self.latest[t].header.stamp, stamp, t)
        self.assertEqual(self.latest["goal"].header.frame_id, "odom")

    def test_2_tf_tree(self):
        for parent, child in (
            ("odom", "base_link"),
            ("base_link", "velodyne"),
            ("base_link", "camera_depth_optical_frame"),
        ):
            deadline = time.monotonic() + 10
            while not self.tf_buffer.can_transform(parent, child, rospy.Time(0)):
                self.assertLess(
                    time.monotonic(), deadline, f"no transform {parent} -> {child}"
                )
                time.sleep(0.05)
            t = self.tf_buffer.lookup_transform(parent, child, rospy.Time(0))
            self.assertEqual(t.child_frame_id, child)
        # Optical frame: its z axis is base_link's x (forward).
        t = self.tf_buffer.lookup_transform(
            "base_link", "camera_depth_optical_frame", rospy.Time(0)
        )
        q = t.transform.rotation
        z_axis = _rotate((q.x, q.y, q.z, q.w), (0, 0, 1))
        np.testing.assert_allclose(z_axis, (1, 0, 0), atol=1e-6)

    def test_3_lockstep_matches_python_bindings(self):
        """The ROS door and the Python door onto the core give the same episode."""
        self.reset(seed=3, index=2)
        clock0 = self.latest["episode"].header.stamp.to_sec()  # the reset status
        sim = core.Simulator(
            core.load_sim_config(rospy.get_param("~config")),
            core.load_scenario(rospy.get_param("~scenario_file")),
        )
        sim.reset(3, 2)
        commands = [(1.0, 0.2 * np.sin(0.3 * k)) for k in range(12)]
        for k, (v, w) in enumerate(commands):
            status = self.step(v, w)
            ref = sim.step(v, w)
            self.assertAlmostEqual(
                status.reward, ref["reward"], places=9, msg=f"step {k}"
            )
            self.assertEqual(status.outcome, ref["outcome"])
            if status.outcome != EpisodeStatus.RUNNING:
                break
        self.assertAlmostEqual(status.episode_return, sim.episode_return, places=6)
        self.assertAlmostEqual(status.path_length_m, sim.path_length_m, places=9)
        self.assertAlmostEqual(
            status.distance_to_goal_m, sim.distance_to_goal_m, places=9
        )
        # One decision = 4 physics steps of 0.1 s on /clock.
        self.assertAlmostEqual(
            status.header.stamp.to_sec() - clock0, 0.4 * (k + 1), places=6
        )

    def test_3b_last_step_has_no_sensor_frames(self):
        """In lockstep every command steps the sim: a decision on an episode's final observation
        would become the next episode's first command, so that observation has no sensor frames."""
        self.reset(seed=3, index=4)
        for _ in range(70):  # straight on into mission 1's obstacle at (-3, 0.5)
            status = self.step(1.0, 0.0)
            if status.outcome != EpisodeStatus.RUNNING:
                break
        self.assertNotEqual(status.outcome, EpisodeStatus.RUNNING)
        time.sleep(0.5)
        with self.cv:
            clouds = set(self.cloud_stamps)
            running = [
                s.header.stamp
                for s in self.statuses
                if s.episode_index == 4
                and s.outcome == EpisodeStatus.RUNNING
                and s.step > 0
            ]
        self.assertNotIn(status.header.stamp, clouds)
        self.assertGreater(len(running), 5)
        self.assertTrue(
            all(t in clouds for t in running[-5:])
        )  # running steps do have clouds

    def test_4_reset_service(self):
        res = self.reset(seed=5, index=7)
        self.assertTrue(res.success, res.message)
        self.assertEqual(
            (res.status.seed, res.status.episode_index, res.status.step), (5, 7, 0)
        )
        ep = core.generate_episode(
            core.load_scenario(rospy.get_param("~scenario_file")), 5, 7
        )
        self.assertAlmostEqual(res.status.start.x, ep["start"][0], places=9)
        bad = self.reset_srv("no_such_scenario", 0, 0)
        self.assertFalse(bad.success)
        self.assertIn("no_such_scenario", bad.message)

    def test_5_invalid_parameter_refuses_to_start(self):
        env = dict(os.environ)
        proc = subprocess.run(
            [
                "rosrun",
                "nodelet",
                "nodelet",
                "standalone",
                "uav_fusion_nav/sim",
                "__name:=bad_sim",
                "_sim/lidar/azimuth_resolution_deg:=-1.0",
            ],
            capture_output=True,
            text=True,
            timeout=30,
            env=env,
        )
        self.assertNotEqual(proc.returncode, 0)
        out = proc.stdout + proc.stderr
        self.assertIn("bad_sim/sim/lidar/azimuth_resolution_deg", out)
        self.assertIn("-1", out)


def _vec(x, y, z):
    from geometry_msgs.msg import Vector3

    return Vector3(x, y, z)


def _rotate(q, v):
    x, y, z, w = q
    r = np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )
    return r @ np.asarray(v, dtype=float)


if __name__ == "__main__":
    rospy.init_node("test_sim_nodelet")
    rostest.rosrun("uav_fusion_nav", "sim_nodelet", SimNodeletTest)
