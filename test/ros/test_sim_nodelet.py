#!/usr/bin/python3
"""rostest: the sim nodelet publishes what it promises and steps in lockstep like the core.

The graph runs on sim time (/use_sim_time) and the sim only advances when commanded, so every wait
here is on the wall clock (Condition timeouts), never rospy.sleep. Sim time only grows (a reset
starts the next episode one decision later), so a stamp names one state: the lockstep republish
timer (republish_period_s, short in the launch) may send a state again with its stamp, and each
step waits for the status of a newer stamp than the state it commanded from.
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

from rostest_helpers import wait_connected, wait_until

WAIT_S = 20.0  # s of wall time: the bound on any one wait

TOPICS = {
    "velodyne_points": PointCloud2,
    "camera/depth/image_rect_raw": Image,
    "camera/depth/camera_info": CameraInfo,
    "odom": Odometry,
    "goal": PoseStamped,
    "episode": EpisodeStatus,
    "/clock": Clock,
}
SENSORS = ("velodyne_points", "camera/depth/image_rect_raw")


class SimNodeletTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.latest = {}
        cls.counts = {}
        cls.statuses = []  # every EpisodeStatus, in order
        cls.sensor_stamps = {t: [] for t in SENSORS}  # stamps of every sensor frame, in order
        cls.cv = threading.Condition()
        cls.subs = [rospy.Subscriber(t, k, cls.on_msg, callback_args=t) for t, k in TOPICS.items()]
        cls.cmd = rospy.Publisher("cmd_vel", Twist, queue_size=1)
        rospy.wait_for_service("reset_episode", timeout=30)
        cls.reset_srv = rospy.ServiceProxy("reset_episode", ResetEpisode)
        cls.tf_buffer = tf2_ros.Buffer()
        cls.tf_listener = tf2_ros.TransformListener(cls.tf_buffer)
        # Both directions: the sim hears the commands, the test every topic, tf included: the
        # sim sends odom -> base_link once per state (tf rejects a repeated stamp), so a /tf
        # connection made after test_1's reset would see no transform until the next step.
        wait_connected(
            publishers=(cls.cmd,),
            subscribers=cls.subs + [cls.tf_listener.tf_sub, cls.tf_listener.tf_static_sub],
        )

    @classmethod
    def on_msg(cls, msg, topic):
        with cls.cv:
            cls.latest[topic] = msg
            cls.counts[topic] = cls.counts.get(topic, 0) + 1
            if topic == "episode":
                cls.statuses.append(msg)
            if topic in SENSORS:
                cls.sensor_stamps[topic].append(msg.header.stamp)
            cls.cv.notify_all()

    def wait_for(self, pred, timeout=10.0, what="condition"):
        with self.cv:
            ok = self.cv.wait_for(pred, timeout=timeout)
        self.assertTrue(ok, f"timed out waiting for {what}")

    def status_after(self, stamp, since=0):
        """The first EpisodeStatus (from index `since` on) of a state newer than `stamp`."""
        with self.cv:
            return next((s for s in self.statuses[since:] if s.header.stamp > stamp), None)

    def reset(self, scenario="", seed=3, index=0):
        res = self.reset_srv(scenario, seed, index)
        if res.success:
            # The reset's own status (the response's stamp), not a step-0 status of an earlier
            # episode of the same index.
            stamp = res.status.header.stamp
            self.wait_for(
                lambda: any(s.header.stamp == stamp for s in self.statuses),
                what="reset status",
            )
            self.current = res.status
        return res

    def step(self, v, w):
        """Sends one command from the current state and returns the status of the state it
        gave: the first of a newer stamp (a republished state, its stamp again, is not)."""
        prev = self.current
        with self.cv:
            n = len(self.statuses)
        self.cmd.publish(Twist(linear=_vec(v, 0, 0), angular=_vec(0, 0, w)))
        status = wait_until(self.cv, lambda: self.status_after(prev.header.stamp, n), WAIT_S)
        self.assertIsNotNone(status, "no step after cmd_vel")
        self.assertEqual(status.step, prev.step + 1)
        self.assertEqual(status.episode_index, prev.episode_index)
        self.current = status
        return status

    def frames_of(self, stamp):
        """The sensor topics that had a frame of `stamp`."""
        with self.cv:
            return [t for t in SENSORS if stamp in self.sensor_stamps[t]]

    def wait_frames(self, stamp, what):
        got = wait_until(self.cv, lambda: len(self.frames_of(stamp)) == len(SENSORS), WAIT_S)
        self.assertTrue(got, f"{what}: frames only on {self.frames_of(stamp)}")

    def test_1_topics_types_frames_encodings_stamps(self):
        res = self.reset()
        self.wait_for(
            lambda: all(t in self.latest for t in TOPICS),
            timeout=15,
            what="every topic",
        )
        cloud = self.latest["velodyne_points"]
        self.assertEqual(cloud.header.frame_id, "velodyne")
        self.assertEqual([f.name for f in cloud.fields], ["x", "y", "z", "intensity", "ring"])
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
        self.assertEqual((odom.header.frame_id, odom.child_frame_id), ("odom", "base_link"))
        # All data of one step carries the sim clock's stamp: the reset's (the state stays until
        # a command; topics arrive on separate connections, /clock too, so wait for each).
        step_topics = (
            "velodyne_points",
            "camera/depth/image_rect_raw",
            "camera/depth/camera_info",
            "odom",
            "episode",
        )

        def stamps():
            with self.cv:
                got = {t: self.latest[t].header.stamp for t in step_topics}
                got["/clock"] = self.latest["/clock"].clock
                return got

        self.wait_for(
            lambda: set(stamps().values()) == {res.status.header.stamp},
            timeout=WAIT_S,
            what=f"the reset's messages (stamp {res.status.header.stamp.to_sec()})",
        )
        self.assertEqual(self.latest["goal"].header.frame_id, "odom")

    def test_2_tf_tree(self):
        self.reset()  # a state of its own: this test's odom -> base_link, whatever ran before
        for parent, child in (
            ("odom", "base_link"),
            ("base_link", "velodyne"),
            ("base_link", "camera_depth_optical_frame"),
        ):
            deadline = time.monotonic() + 10
            while not self.tf_buffer.can_transform(parent, child, rospy.Time(0)):
                self.assertLess(time.monotonic(), deadline, f"no transform {parent} -> {child}")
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
        clock0 = self.reset(seed=3, index=2).status.header.stamp.to_sec()
        sim = core.Simulator(
            core.load_sim_config(rospy.get_param("~config")),
            core.load_scenario(rospy.get_param("~scenario_file")),
        )
        sim.reset(3, 2)
        t0 = sim.sim_time_s
        commands = [(1.0, 0.2 * np.sin(0.3 * k)) for k in range(12)]
        for k, (v, w) in enumerate(commands):
            status = self.step(v, w)
            ref = sim.step(v, w)
            self.assertAlmostEqual(status.reward, ref["reward"], places=9, msg=f"step {k}")
            self.assertEqual(status.outcome, ref["outcome"])
            if status.outcome != EpisodeStatus.RUNNING:
                break
        self.assertAlmostEqual(status.episode_return, sim.episode_return, places=6)
        self.assertAlmostEqual(status.path_length_m, sim.path_length_m, places=9)
        self.assertAlmostEqual(status.distance_to_goal_m, sim.distance_to_goal_m, places=9)
        # /clock advances as the core's sim time: 4 physics steps of 0.1 s per decision, fewer
        # in the one that ends the flight (a collision under the truth rule ends it mid-way).
        self.assertAlmostEqual(status.header.stamp.to_sec() - clock0, sim.sim_time_s - t0, places=6)
        self.assertGreater(sim.sim_time_s - t0, 0.4 * k)

    def test_3b_last_step_has_no_sensor_frames(self):
        """In lockstep every command steps the sim: a decision on an episode's final observation
        would become the next episode's first command, so that observation has no sensor frames."""
        start = self.reset(seed=3, index=4).status.header.stamp
        # Each running state has its cloud and depth image; waiting for them before the next
        # command (as the stack does) keeps at most one state's frames in flight.
        self.wait_frames(start, "the reset")
        running = 0
        for _ in range(70):  # straight on into mission 1's obstacle at (-3, 0.5)
            status = self.step(1.0, 0.0)
            if status.outcome != EpisodeStatus.RUNNING:
                break
            running += 1
            self.wait_frames(status.header.stamp, f"step {status.step}")
        self.assertNotEqual(status.outcome, EpisodeStatus.RUNNING)
        self.assertGreater(running, 5)
        last = status.header.stamp
        # The next episode starts (auto_reset) one decision later, with frames. Each topic comes
        # in order: once it has a frame newer than the last state, a frame of that state would
        # have come before.
        later = wait_until(
            self.cv,
            lambda: all(any(t > last for t in self.sensor_stamps[s]) for s in SENSORS),
            WAIT_S,
        )
        self.assertTrue(later, "no frames of the next episode")
        self.assertEqual(self.frames_of(last), [], "the episode's last state has frames")

    def test_4_reset_service(self):
        res = self.reset(seed=5, index=7)
        self.assertTrue(res.success, res.message)
        self.assertEqual((res.status.seed, res.status.episode_index, res.status.step), (5, 7, 0))
        ep = core.generate_episode(core.load_scenario(rospy.get_param("~scenario_file")), 5, 7)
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
