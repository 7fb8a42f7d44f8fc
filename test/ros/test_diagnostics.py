#!/usr/bin/python3
"""rostest: every nodelet reports its health on /diagnostics.

sim_navigation.launch flies mission_1 in lockstep with its default model. The test waits for a
status from each nodelet (named "<nodelet>: <title>" by diagnostic_updater) that carries the keys
the operators' docs list, checks that the policy names the model, that the goal guide's update
and the actor's LiDAR branch ran ahead of the depth features and that commands were decided and
checked, then sends one cloud without z on velodyne_points and waits for its drop
(cause missing_field) in the lidar_downsample and safety_filter statuses.
"""

import json
import os
import re
import threading
import time
import unittest

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from sensor_msgs.msg import PointCloud2

from test_bad_input import CLOUD_DEFECTS, cloud, mutated

WAIT = 60.0  # s of wall time: the bound on any one wait
NS = "uav"
LIDAR_SEEN = f"/{NS}/velodyne_points: last valid (s ago)"  # lidar_downsample: "never" before one
CLOUD = f"/{NS}/velodyne_points"
INPUT_KEYS = (
    "rate (Hz)",
    "received",
    "last valid (s ago)",
    "handling time mean (ms)",
    "handling time mean since start (ms)",
    "handling time max since start (ms)",
    "dropped",
)
TIME_KEYS = ("time mean (ms)", "time p99 (ms)", "time max (ms)")
# nodelet -> (its input topics, keys of its own)
EXPECTED = {
    "sim": (["cmd_vel"], ["scenario", "mode", "episode index", "step", "episodes done"]),
    "lidar_downsample": (["velodyne_points"], ["bins"]),
    "depth_encoder": (["camera/depth/image_rect_raw", "episode"], ["model id"]),
    "policy": (
        ["scan_128", "depth_features", "odom", "goal"],
        [
            "planner",
            "model id",
            "decider",
            "decisions",
            "decision rate (Hz)",
            "watchdog zero commands",
            "failed decisions",
        ]
        + ["decision " + k for k in TIME_KEYS],
    ),
    "safety_filter": (
        ["cmd_vel_raw", "odom", "velodyne_points", "episode"],
        ["enabled", "commands", "interventions", "interventions in window"]
        + ["commands " + a for a in ("PASSED", "MODIFIED", "STOPPED", "STALE", "BYPASS")]
        + ["check " + k for k in TIME_KEYS],
    ),
}


def nodelet_of(status):
    """'uav/policy: decision (sacp)' -> 'policy' (None for other nodes' statuses)."""
    head = status.name.split(":", 1)[0]
    prefix = NS + "/"
    return head[len(prefix) :] if head.startswith(prefix) else None


def values(status):
    return {kv.key: kv.value for kv in status.values}


class DiagnosticsTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.cv = threading.Condition()
        cls.latest = {}  # nodelet -> its newest status
        cls.history = {}  # nodelet -> every status since start
        rospy.Subscriber("/diagnostics", DiagnosticArray, cls.on_diagnostics)

    @classmethod
    def on_diagnostics(cls, msg):
        with cls.cv:
            for s in msg.status:
                n = nodelet_of(s)
                if n is None or s.message == "Node starting up":
                    continue  # diagnostic_updater's placeholder carries no keys
                cls.latest[n] = s
                cls.history.setdefault(n, []).append(s)
            cls.cv.notify_all()

    def wait(self, condition, what, timeout=WAIT):
        """Waits until condition() is true; returns that value."""
        with self.cv:
            result = self.cv.wait_for(condition, timeout=timeout)
            self.assertTrue(result, what)
            return result

    def value(self, nodelet, key):
        with self.cv:
            return values(self.latest[nodelet]).get(key)

    def test_00_each_nodelet_reports_the_documented_keys(self):
        def decided_and_checked():
            if set(EXPECTED) - set(self.latest):
                return False
            v = values(self.latest["policy"])
            s = values(self.latest["safety_filter"])
            # each nodelet reports on its own timer: lidar_downsample's latest status may still
            # be one from before the first cloud when the others have decided and checked
            cloud = values(self.latest["lidar_downsample"]).get(LIDAR_SEEN, "never")
            return (
                int(v.get("decisions", 0)) > 5
                and int(s.get("commands", 0)) > 5
                and cloud != "never"
            )

        self.wait(decided_and_checked, "no status with decisions from every nodelet")
        with self.cv:
            latest = dict(self.latest)
        for nodelet, (topics, own) in EXPECTED.items():
            s = latest[nodelet]
            v = values(s)
            keys = ["window (s)"] + own
            keys += [f"/{NS}/{t}: {k}" for t in topics for k in INPUT_KEYS]
            missing = [k for k in keys if k not in v]
            self.assertFalse(missing, f"{s.name}: missing keys {missing}; has {sorted(v)}")
            self.assertIn(
                s.level, (DiagnosticStatus.OK, DiagnosticStatus.WARN, DiagnosticStatus.ERROR)
            )
            self.assertTrue(s.message, f"{s.name}: empty message")
            self.assertTrue(s.hardware_id, f"{s.name}: no hardware_id")
        # The stack runs (the wait saw a valid cloud, decisions and checked commands).
        # The time each cloud took to handle is measured, not a placeholder: positive, and the
        # mean at most the max.
        d = values(latest["lidar_downsample"])
        mean = float(d[f"/{NS}/velodyne_points: handling time mean since start (ms)"])
        longest = float(d[f"/{NS}/velodyne_points: handling time max since start (ms)"])
        self.assertGreater(mean, 0.0)
        self.assertLessEqual(mean, longest)
        s = values(latest["safety_filter"])
        self.assertEqual(s["enabled"], "true")
        self.assertEqual(int(s["commands BYPASS"]), 0)
        checked = sum(int(s["commands " + a]) for a in ("PASSED", "MODIFIED", "STOPPED"))
        self.assertGreater(checked, 0)
        self.assertEqual(
            int(s["commands"]),
            sum(
                int(s["commands " + a])
                for a in ("PASSED", "MODIFIED", "STOPPED", "STALE", "BYPASS")
            ),
        )

    def test_01_policy_names_the_shipped_model(self):
        model_dir = rospy.get_param("~model_dir")
        with open(os.path.join(model_dir, "manifest.json")) as f:
            model_id = json.load(f)["model_id"]
        self.wait(lambda: "policy" in self.latest and "depth_encoder" in self.latest, "no status")
        self.assertEqual(self.value("policy", "model id"), model_id)
        self.assertEqual(self.value("depth_encoder", "model id"), model_id)
        self.assertEqual(self.value("policy", "planner"), "sacp")

    def test_01b_the_goal_guide_is_updated_ahead_of_the_depth_features(self):
        # The shipped model reads the goal guide: its update runs when the scan comes, while the
        # CNN still works (ObservationAssembler::prepareGuide), and the decision reads that plan.
        pattern = re.compile(
            r"on; (\d+) of (\d+) decisions on the straight line \(no path\), (\d+) updated ahead"
        )

        def counts():
            if "policy" not in self.latest:
                return None
            m = pattern.match(self.value("policy", "goal guide") or "")
            return tuple(int(g) for g in m.groups()) if m else None

        straight, decisions, ahead = self.wait(
            lambda: (c := counts()) is not None and c[1] >= 20 and c, "no goal guide counts"
        )
        self.assertLessEqual(straight, decisions)
        self.assertGreater(ahead, 0, "no decision read a guide update made ahead")
        self.assertLessEqual(ahead, decisions)

    def test_01c_the_lidar_branch_runs_ahead_of_the_depth_features(self):
        # The shipped actor has its LiDAR branch as a method of its own: the policy runs it when
        # the scan comes (Decider::prepareLidar) and the decision on the features reuses it.
        pattern = re.compile(r"(\d+) of (\d+) decisions")

        def counts():
            if "policy" not in self.latest:
                return None
            key = "LiDAR branch ahead of the depth features"
            m = pattern.match(self.value("policy", key) or "")
            return tuple(int(g) for g in m.groups()) if m else None

        ahead, decisions = self.wait(
            lambda: (c := counts()) is not None and c[1] >= 20 and c, "no LiDAR branch counts"
        )
        self.assertGreater(ahead, 0, "no decision reused a LiDAR branch run ahead")
        self.assertLessEqual(ahead, decisions)

    def test_02_a_cloud_without_z_is_counted_as_missing_field(self):
        key = f"{CLOUD}: dropped (missing_field)"
        total = f"{CLOUD}: dropped"
        nodelets = ("lidar_downsample", "safety_filter")
        self.wait(lambda: all(n in self.latest for n in nodelets), "no status")
        with self.cv:
            before = {n: int(values(self.latest[n]).get(key, 0)) for n in nodelets}
            seen = {n: len(self.history[n]) for n in nodelets}
        pub = rospy.Publisher(CLOUD, PointCloud2, queue_size=1)
        # One connection: both nodelets subscribe in the one manager process.
        self.wait(lambda: pub.get_num_connections() >= 1, "stack did not subscribe to the cloud")
        bad = mutated(cloud, dict(CLOUD_DEFECTS)["no z (x, y, intensity)"])

        def counted():
            return all(int(values(self.latest[n]).get(key, 0)) > before[n] for n in nodelets)

        # lidar_downsample's queue holds one cloud: a sim cloud arriving before ours is read
        # replaces it unseen. So one bad cloud every few seconds until both have counted one.
        sent, deadline = 0, time.monotonic() + WAIT
        while time.monotonic() < deadline:
            pub.publish(bad(rospy.get_time() or 1.0))
            sent += 1
            with self.cv:
                if self.cv.wait_for(counted, timeout=3.0):
                    break
        with self.cv:
            self.assertTrue(counted(), f"'{key}' did not go up in {nodelets} ({sent} sent)")
            for n in nodelets:
                v = values(self.latest[n])
                self.assertLessEqual(int(v[key]), before[n] + sent, f"{n}: {sent} bad clouds sent")
                self.assertGreaterEqual(int(v[total]), int(v[key]))
                # The window that saw the drop says so, at WARN at least.
                first = next(
                    s for s in self.history[n][seen[n] :] if int(values(s).get(key, 0)) > before[n]
                )
                self.assertGreaterEqual(first.level, DiagnosticStatus.WARN, first.message)
                self.assertIn("missing_field", first.message)
                self.assertIn(CLOUD, first.message)


if __name__ == "__main__":
    rospy.init_node("test_diagnostics")
    rostest.rosrun("uav_fusion_nav", "diagnostics", DiagnosticsTest)
