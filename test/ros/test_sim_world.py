#!/usr/bin/python3
"""rostest: the sim nodelet's moving obstacles and disturbances are the core simulator's.

Lockstep: each command steps one decision; every wait is on the wall clock with a deadline. The
test flies the same commands through the bindings (the same config and scenario file, the wind
and drift the launch sets) and compares the ground truth, the odometry and the cloud with it.
"""

import math
import threading
import unittest

import numpy as np
import rosgraph
import rospy
import rostest
import uav_fusion_nav_sim as core
import yaml
from geometry_msgs.msg import Twist, Vector3
from nav_msgs.msg import Odometry
from sensor_msgs import point_cloud2
from sensor_msgs.msg import PointCloud2
from uav_fusion_nav.msg import EpisodeStatus, ObstacleStates
from uav_fusion_nav.srv import ResetEpisode

from rostest_helpers import wait_connected, wait_until

WAIT_S = 20.0
SEED = 2
OVERLAY = {
    "wind": {"mean_mps": 2.0, "gust_std_mps": 0.5},
    "odometry": {"position_walk_m_sqrt_s": 0.2, "yaw_walk_rad_sqrt_s": 0.01},
}
COMMANDS = [(0.3, 0.2 * math.sin(0.5 * k)) for k in range(12)]  # 1.4 m: short of the pole


def _yaw(q):
    return math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))


class SimWorldTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.cv = threading.Condition()
        cls.by_stamp = {}  # stamp -> {topic: msg}
        cls.statuses = []
        topics = {
            "episode": EpisodeStatus,
            "odom": Odometry,
            "ground_truth/odom": Odometry,
            "ground_truth/obstacles": ObstacleStates,
            "velodyne_points": PointCloud2,
        }
        cls.subs = [rospy.Subscriber(t, k, cls.on_msg, callback_args=t) for t, k in topics.items()]
        cls.cmd = rospy.Publisher("cmd_vel", Twist, queue_size=1)
        rospy.wait_for_service("reset_episode", timeout=30)
        cls.reset_srv = rospy.ServiceProxy("reset_episode", ResetEpisode)
        wait_connected(publishers=(cls.cmd,), subscribers=cls.subs)

    @classmethod
    def on_msg(cls, msg, topic):
        with cls.cv:
            cls.by_stamp.setdefault(msg.header.stamp, {})[topic] = msg
            if topic == "episode":
                cls.statuses.append(msg)
            cls.cv.notify_all()

    def complete(self, stamp):
        got = self.by_stamp.get(stamp, {})
        need = ("odom", "ground_truth/odom", "ground_truth/obstacles", "velodyne_points")
        return got if all(t in got for t in need) else None

    def fly(self):
        """Resets to episode 0 of SEED and flies COMMANDS; returns the messages of each state."""
        res = self.reset_srv("", SEED, 0)
        self.assertTrue(res.success, res.message)
        stamp = res.status.header.stamp
        states = [wait_until(self.cv, lambda: self.complete(stamp), WAIT_S)]
        self.assertIsNotNone(states[0], "no ground truth, odom and cloud of the reset's state")
        for v, w in COMMANDS:
            with self.cv:
                n = len(self.statuses)
            self.cmd.publish(Twist(linear=Vector3(v, 0, 0), angular=Vector3(0, 0, w)))
            status = wait_until(
                self.cv,
                lambda n=n, stamp=stamp: next(
                    (s for s in self.statuses[n:] if s.header.stamp > stamp), None
                ),
                WAIT_S,
            )
            self.assertIsNotNone(status, "no step after cmd_vel")
            self.assertEqual(status.outcome, EpisodeStatus.RUNNING)
            stamp = status.header.stamp
            states.append(wait_until(self.cv, lambda stamp=stamp: self.complete(stamp), WAIT_S))
            self.assertIsNotNone(states[-1], f"incomplete state at {stamp.to_sec()}")
        return states

    def reference(self):
        base = yaml.safe_load(open(rospy.get_param("~config")).read())
        for k, v in OVERLAY.items():
            base.setdefault(k, {}).update(v)
        s = core.Simulator(
            core.parse_sim_config(yaml.safe_dump(base)),
            core.load_scenario(rospy.get_param("~scenario_file")),
        )
        s.reset(SEED, 0)
        out = [(s.moving_states(), s.uav_state(), s.odometry_state())]
        for v, w in COMMANDS:
            s.step(v, w)
            out.append((s.moving_states(), s.uav_state(), s.odometry_state()))
        return out

    def test_moving_obstacles_drift_and_truth_are_the_cores(self):
        states = self.fly()
        ref = self.reference()
        moved = 0.0
        drift = []
        for k, (got, (moving, truth, odom)) in enumerate(zip(states, ref, strict=True)):
            obstacles = [o for o in got["ground_truth/obstacles"].obstacles if o.moving]
            self.assertEqual(len(obstacles), 3)
            for o, m in zip(obstacles, moving, strict=True):
                np.testing.assert_allclose([o.x_m, o.y_m, o.vx_mps, o.vy_mps], m, atol=1e-9)
            moved = max(
                moved, abs(obstacles[0].y_m - states[0]["ground_truth/obstacles"].obstacles[0].y_m)
            )
            p = got["ground_truth/odom"].pose.pose
            np.testing.assert_allclose(
                [p.position.x, p.position.y, _yaw(p.orientation)], truth[:3], atol=1e-6
            )
            q = got["odom"].pose.pose
            np.testing.assert_allclose(
                [q.position.x, q.position.y, _yaw(q.orientation)], odom[:3], atol=1e-6
            )
            drift.append(math.hypot(q.position.x - p.position.x, q.position.y - p.position.y))
            # the cloud has returns on the crossing pole (radius 0.4 m) where the truth puts it,
            # placed with the true pose (sensor 0.1 m above the body centre, level)
            yaw = _yaw(p.orientation)
            pts = np.array(list(point_cloud2.read_points(got["velodyne_points"], ("x", "y", "z"))))
            wx = p.position.x + pts[:, 0] * math.cos(yaw) - pts[:, 1] * math.sin(yaw)
            wy = p.position.y + pts[:, 0] * math.sin(yaw) + pts[:, 1] * math.cos(yaw)
            pole = obstacles[0]
            d = np.hypot(wx - pole.x_m, wy - pole.y_m)
            near = d[d < 1.0]
            self.assertGreater(near.size, 10, f"state {k}: no returns on the crossing pole")
            self.assertLess(abs(np.median(near) - 0.4), 0.05, f"state {k}")
        self.assertGreater(moved, 0.5, "the crossing pole did not move")
        self.assertGreater(max(drift), 0.01, "odom never drifted from the truth")

    def test_no_node_but_the_test_reads_the_ground_truth(self):
        _, subscribers, _ = rosgraph.Master(rospy.get_name()).getSystemState()
        me = rospy.get_name()
        for topic, nodes in subscribers:
            if "ground_truth" in topic:
                self.assertEqual(nodes, [me], topic)


if __name__ == "__main__":
    rospy.init_node("test_sim_world")
    rostest.rosrun("uav_fusion_nav", "sim_world", SimWorldTest)
