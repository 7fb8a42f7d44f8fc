#!/usr/bin/python3
"""rostest: every navigation nodelet refuses to start on an invalid parameter, naming it."""

import subprocess
import unittest

import rospy
import rostest

# nodelet type, private parameter assignment, parameter the error must name, and what else the
# message must say (each case runs under its own node name: private parameters set by rosrun stay
# on the master after the node exits)
CASES = [
    ("lidar_downsample", "_max_range_m:=-2.0", "max_range_m"),
    ("lidar_downsample", "_num_bins:=0", "num_bins"),
    ("lidar_downsample", "_z_max_m:=-1.0", "z_max_m", "greater than -0.5"),
    ("depth_encoder", "_model_dir:=/nonexistent/model", "model_dir"),
    ("depth_encoder", "_frame_spacing_s:=-0.4", "frame_spacing_s"),
    ("depth_encoder", "_max_rate_hz:=0.5", "max_rate_hz", "[1, 1000]"),
    ("policy", "_decision_mode:=sometimes", "decision_mode"),
    ("policy", "_geofence:=[1.0,-1.0,0.0,5.0]", "geofence", "x_min < x_max"),
    ("policy", "_geofence:=[0.0,1.0,2.0]", "geofence"),
    ("policy", "_geofence:=arena", "geofence"),
    ("sim", "_camera_rate_hz:=0.0", "camera_rate_hz"),
    ("sim", "_odom_rate_hz:=-50.0", "odom_rate_hz"),
    ("policy", "_stale_timeout_s:=-1.0", "stale_timeout_s"),
    ("policy", "_model_dir:=/nonexistent/model", "model_dir"),
    # ~sim, the config the stack runs with: invalid, or another observation than the model's
    ("policy", "_sim/uav/dt_s:=-0.1", "sim/uav/dt_s"),
    ("policy", "_sim/uav/steps_per_decision:=5", "sim", "/observation/decision_period_s"),
    ("policy", "_sim/lidar_bins/max_range_m:=20.0", "sim", "/observation/lidar/max_range_m"),
    ("safety_filter", "_horizon_s:=-1.0", "horizon_s"),
    ("safety_filter", "_reverse_mps:=9.0", "reverse_mps", "[0, 5]"),
    ("safety_filter", "_sim/uav/v_max_mps:=0.0", "sim/uav/v_max_mps"),
    ("apf_planner", "_apf/k_w:=-1.0", "apf/k_w"),
    ("dwa_planner", "_dwa/v_samples:=1", "dwa/v_samples"),
    ("dwa_planner", "_sim/uav/w_max_radps:=-1.0", "sim/uav/w_max_radps"),
]


class InvalidParameterTest(unittest.TestCase):
    def test_each_nodelet_refuses_to_start_naming_the_parameter(self):
        for i, (nodelet, assignment, param, *says) in enumerate(CASES):
            with self.subTest(nodelet=nodelet, param=assignment):
                name = f"bad_node_{i}"
                expected = f"/{name}/{param}"
                proc = subprocess.run(
                    [
                        "rosrun",
                        "nodelet",
                        "nodelet",
                        "standalone",
                        f"uav_fusion_nav/{nodelet}",
                        f"__name:={name}",
                        assignment,
                    ],
                    capture_output=True,
                    text=True,
                    timeout=60,
                )
                out = proc.stdout + proc.stderr
                self.assertNotEqual(proc.returncode, 0, out)
                self.assertIn(expected, out)
                self.assertIn("refuses to start", out)
                for text in says:
                    self.assertIn(text, out)


if __name__ == "__main__":
    rospy.init_node("test_invalid_parameters")
    rostest.rosrun("uav_fusion_nav", "invalid_parameters", InvalidParameterTest)
