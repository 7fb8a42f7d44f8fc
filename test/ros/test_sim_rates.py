#!/usr/bin/python3
"""rostest: real sensor rates (sim_rates.test: sim_navigation.launch, free mode, factor 4).

The sim publishes the point cloud, the depth image and odometry at their own rates (10 / 30 /
50 Hz of sim time, the defaults) and the policy decides every 0.4 s (the manifest's
decision_period_s) on the latest of them. Rates are measured on the stamps (sim time), which a
loaded machine cannot bend: the median spacing of each topic's stamps is its period, and the
count over the span of the run is its rate (a sim skipping samples, or at another rate, fails
either). The episodes of mission_1 with the shipped model must mostly succeed (lockstep: see
docs/nodelets.md for the figures). Clouds and images are read as raw bytes (their header stamp
only), so the test costs little of the machine it measures.
"""

import struct
import threading
import unittest

import numpy as np
import rospy
import rostest
from nav_msgs.msg import Odometry
from uav_fusion_nav.msg import DecisionStats, EpisodeStatus

from rostest_helpers import wait_connected, wait_until

RATES_HZ = {"velodyne_points": 10.0, "camera/depth/image_rect_raw": 30.0, "odom": 50.0}
DECISION_PERIOD_S = 0.4  # the launch default, models/sacp_fusion_compact/manifest.json
WALL_S_PER_EPISODE = 25.0  # s of wall time: the bound on one episode (about 6 s at factor 4)


def header_stamp(raw):
    """The stamp of a serialized message that starts with a std_msgs/Header (seq, secs, nsecs)."""
    _, secs, nsecs = struct.unpack_from("<III", raw, 0)
    return secs + 1e-9 * nsecs


class SimRatesTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.cv = threading.Condition()
        cls.stamps = {topic: [] for topic in RATES_HZ}
        cls.decisions = []  # stamps of the non-stale decisions
        cls.outcomes = {}  # episode index -> final outcome, of the episodes the stack flew whole
        cls.first = None  # the episode under way when the stack's first decision came
        subs = [
            rospy.Subscriber(
                "velodyne_points", rospy.AnyMsg, cls.on_raw, "velodyne_points", queue_size=50
            ),
            rospy.Subscriber(
                "camera/depth/image_rect_raw",
                rospy.AnyMsg,
                cls.on_raw,
                "camera/depth/image_rect_raw",
                queue_size=50,
            ),
            rospy.Subscriber("odom", Odometry, cls.on_odom, queue_size=100),
            rospy.Subscriber("decision_stats", DecisionStats, cls.on_decision, queue_size=20),
            rospy.Subscriber("episode", EpisodeStatus, cls.on_status, queue_size=100),
        ]
        wait_connected(subscribers=subs)

    @classmethod
    def on_raw(cls, msg, topic):
        with cls.cv:
            cls.stamps[topic].append(header_stamp(msg._buff))

    @classmethod
    def on_odom(cls, msg):
        with cls.cv:
            cls.stamps["odom"].append(msg.header.stamp.to_sec())

    @classmethod
    def on_decision(cls, msg):
        if not msg.stale:
            with cls.cv:
                cls.decisions.append(msg.header.stamp.to_sec())

    @classmethod
    def on_status(cls, msg):
        # The sim runs while the stack loads its models: the episode under way at the first
        # decision may have hovered for a while, so only later episodes count.
        with cls.cv:
            if cls.first is None:
                if cls.decisions:
                    cls.first = msg.episode_index
                return
            if msg.outcome != EpisodeStatus.RUNNING and msg.episode_index > cls.first:
                cls.outcomes.setdefault(msg.episode_index, msg.outcome)
                cls.cv.notify_all()

    def assert_rate(self, name, stamps, rate_hz, spacing_tol):
        """Median spacing within `spacing_tol` (relative) of the period; count over the span within
        [0.9, 1.05] of the rate (the episode resets' gaps, one decision period each, included)."""
        t = np.unique(np.asarray(stamps))
        self.assertGreater(len(t), 20, f"{name}: {len(t)} messages")
        median = float(np.median(np.diff(t)))
        rate = (len(t) - 1) / (t[-1] - t[0])
        rospy.loginfo(
            "%s: %d messages over %.1f s of sim time: %.2f Hz, median spacing %.4f s "
            "(configured %.1f Hz)",
            name,
            len(t),
            t[-1] - t[0],
            rate,
            median,
            rate_hz,
        )
        self.assertAlmostEqual(median, 1.0 / rate_hz, delta=spacing_tol / rate_hz, msg=name)
        self.assertGreater(rate, 0.9 * rate_hz, name)
        self.assertLess(rate, 1.05 * rate_hz, name)

    def test_rates_decision_period_and_success(self):
        n = rospy.get_param("~episodes")
        done = wait_until(self.cv, lambda: len(self.outcomes) >= n, n * WALL_S_PER_EPISODE + 30.0)
        with self.cv:
            outcomes = dict(self.outcomes)
            stamps = {k: list(v) for k, v in self.stamps.items()}
            decisions = list(self.decisions)
        self.assertTrue(done, f"only {len(outcomes)} of {n} episodes ended")
        for topic, rate_hz in RATES_HZ.items():
            self.assert_rate(topic, stamps[topic], rate_hz, 0.02)
        # Decision stamps are those of the newest input (odometry, 0.02 s apart): +-0.02 s.
        self.assert_rate("decisions", decisions, 1.0 / DECISION_PERIOD_S, 0.05)
        successes = sum(o == EpisodeStatus.SUCCESS for o in outcomes.values())
        rospy.loginfo("%d of %d episodes succeeded: %s", successes, len(outcomes), outcomes)
        self.assertGreaterEqual(successes, rospy.get_param("~min_successes"), outcomes)


if __name__ == "__main__":
    rospy.init_node("test_sim_rates")
    rostest.rosrun("uav_fusion_nav", "sim_rates", SimRatesTest)
