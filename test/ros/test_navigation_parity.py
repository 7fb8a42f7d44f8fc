#!/usr/bin/python3
"""rostest: the ROS stack decides exactly as the core would.

The sim runs in lockstep with lidar_downsample, depth_encoder and policy. For every decision the
stack makes (DecisionStats.command), this test computes the action the same TorchScript files give
on the observation the core builds (Python bindings, same episode, same commands so far). Equal
actions mean the nodelets rebuilt the training observation from the ROS topics: tf2 transform,
PCL binning, OpenCV depth stack, state normalisation.
"""

import threading
import time
import unittest

import numpy as np
import rospy
import rostest
import torch
import uav_fusion_nav_sim as core
from geometry_msgs.msg import Twist
from sensor_msgs.msg import LaserScan
from uav_fusion_nav.msg import DecisionStats, DepthFeatures, EpisodeStatus
from uav_fusion_nav.srv import ResetEpisode


class NavigationParityTest(unittest.TestCase):
    def setUp(self):
        self.stats = []
        self.cv = threading.Condition()
        rospy.Subscriber("decision_stats", DecisionStats, self.on_stats)
        rospy.Subscriber("episode", EpisodeStatus, self.on_episode)
        rospy.Subscriber("scan_128", LaserScan, self.on_any, callback_args="scan")
        rospy.Subscriber("depth_features", DepthFeatures, self.on_any, callback_args="feat")
        self.episodes = []
        self.by_stamp = {"scan": {}, "feat": {}}
        self.cmd = rospy.Publisher("cmd_vel", Twist, queue_size=10)
        rospy.wait_for_service("reset_episode", timeout=30)
        self.reset = rospy.ServiceProxy("reset_episode", ResetEpisode)
        deadline = time.monotonic() + 30
        while self.cmd.get_num_connections() == 0 and time.monotonic() < deadline:
            time.sleep(0.05)
        # The stack may come up after us: wait until scans and features reach this node (the
        # lockstep sim republishes its state every second until a command arrives).
        with self.cv:
            ok = self.cv.wait_for(
                lambda: self.by_stamp["scan"] and self.by_stamp["feat"], timeout=60
            )
        self.assertTrue(ok, "no scan_128 / depth_features from the stack")

    def on_any(self, msg, kind):
        with self.cv:
            self.by_stamp[kind][msg.header.stamp.to_nsec()] = msg
            self.cv.notify_all()

    def on_stats(self, msg):
        with self.cv:
            self.stats.append(msg)
            self.cv.notify_all()

    def on_episode(self, msg):
        with self.cv:
            self.episodes.append(msg)
            self.cv.notify_all()

    def test_commands_match_the_core_observation(self):
        model_dir = rospy.get_param("~model_dir")
        actor = torch.jit.load(f"{model_dir}/actor.pt")
        encoder = torch.jit.load(f"{model_dir}/depth_encoder.pt")
        sim = core.Simulator(
            core.load_sim_config(rospy.get_param("~config")),
            core.load_scenario(rospy.get_param("~scenario_file")),
        )
        seed = rospy.get_param("~seed")
        sim.reset(seed, 0)
        start = self.reset("", seed, 0).status.header.stamp.to_nsec()
        compared = 0
        for k in range(25):
            with self.cv:
                ok = self.cv.wait_for(
                    lambda k=k: len([s for s in self.stats if s.header.stamp.to_nsec() >= start])
                    > k,
                    timeout=30,
                )
                mine = [s for s in self.stats if s.header.stamp.to_nsec() >= start]
            self.assertTrue(ok, f"no decision {k} from the stack")
            cmd = mine[k].command
            stamp = mine[k].header.stamp.to_nsec()
            obs = sim.observation()
            with self.cv:  # topics race each other: wait for this stamp's scan and features
                self.cv.wait_for(
                    lambda stamp=stamp: stamp in self.by_stamp["scan"]
                    and stamp in self.by_stamp["feat"],
                    timeout=10,
                )
                scan, feat = (
                    self.by_stamp["scan"].get(stamp),
                    self.by_stamp["feat"].get(stamp),
                )
            self.assertIsNotNone(
                scan,
                f"decision {k} at {stamp} without a scan of its stamp; "
                f"scans: {sorted(self.by_stamp['scan'])[-5:]}",
            )
            np.testing.assert_allclose(
                np.asarray(scan.ranges),
                sim.lidar_bins_m(),
                atol=1e-4,
                err_msg=f"scan_128 of decision {k}",
            )
            with torch.no_grad():
                feats = encoder(torch.from_numpy(obs["depth"][None]))
            self.assertIsNotNone(
                feat,
                f"decision {k} at {stamp} without depth features of its "
                f"stamp; features: {sorted(self.by_stamp['feat'])[-5:]}",
            )
            np.testing.assert_allclose(
                np.asarray(feat.features),
                feats[0].numpy(),
                atol=1e-4,
                err_msg=f"depth features of decision {k}",
            )
            with torch.no_grad():
                a = actor(
                    torch.from_numpy(obs["lidar"][None]),
                    feats,
                    torch.from_numpy(obs["state"][None]),
                )[0].numpy()
            np.testing.assert_allclose(
                [cmd.linear.x, cmd.angular.z], a, atol=2e-4, err_msg=f"decision {k}"
            )
            self.assertFalse(mine[k].stale)
            self.assertGreater(mine[k].total_ms, 0.0)
            compared += 1
            self.cmd.publish(cmd)  # relay the stack's command to the sim
            r = sim.step(cmd.linear.x, cmd.angular.z)
            if r["terminated"] or r["truncated"]:
                break
        self.assertGreaterEqual(compared, 3)
        # The sim's own record of the episode agrees with the Python replay.
        with self.cv:
            self.cv.wait_for(
                lambda: any(e.step == sim.step_count for e in self.episodes), timeout=10
            )
            status = [e for e in self.episodes if e.step == sim.step_count and e.episode_index == 0]
        self.assertTrue(status)
        self.assertAlmostEqual(status[0].episode_return, sim.episode_return, places=5)


if __name__ == "__main__":
    rospy.init_node("test_navigation_parity")
    time.sleep(0.1)
    rostest.rosrun("uav_fusion_nav", "navigation_parity", NavigationParityTest)
