#!/usr/bin/python3
"""rostest: bad input on every topic the stack subscribes to never kills it or moves the UAV.

The stack (navigation.launch: nodelet manager + lidar_downsample, depth_encoder, policy and
safety_filter) flies a UAV that hovers at the origin of an empty world, goal 10 m ahead. The test
plays the sensors, tf and the clock step by step (DT of sim time a step, each step's messages
stamped alike), so the stack's outputs are matched to inputs by stamp and its watchdogs see time
pass while the inputs are bad. In that static world the stack's command is the same at every step
once it has one depth frame: the reference command.

Each bad-input case sends, step after step, malformed messages on one topic (the others stay good)
and asserts: the manager's services answer and list every nodelet; the nodelets whose input is
still good publish for every step; no decision is taken on the bad input; every command sent while
the input is bad is zero, and one is sent (the watchdogs stop the UAV); every cmd_vel is finite;
when good input returns, each nodelet publishes for the same stamp and the command is the
reference again. The sim's cmd_vel (the sim runs beside the stack in /sim_check, lockstep, own
clock) and time running backwards (a looping bag) are covered too.
"""

import hashlib
import math
import os
import struct
import threading
import time
import unittest

import numpy as np
import rospkg
import rospy
import rostest
import tf2_ros
from genpy.dynamic import generate_dynamic
from geometry_msgs.msg import PoseStamped, TransformStamped, Twist, Vector3
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Image, LaserScan, PointCloud2, PointField
from uav_fusion_nav.msg import DecisionStats, DepthFeatures, EpisodeStatus, SafetyStatus

from rostest_helpers import hover_odometry

DT = 0.25  # s of sim time per step (the stack runs with stale_timeout_s 0.5)
WAIT = 20.0  # s of wall time: the bound on any one wait
NAN, INF = float("nan"), float("inf")
NODELETS = ("lidar_downsample", "depth_encoder", "policy", "safety_filter")
CLOUD, IMAGE, ODOM = "velodyne_points", "camera/depth/image_rect_raw", "odom"
SCAN, FEATURES, GOAL, EPISODE = "scan_128", "depth_features", "goal", "episode"
CMD_RAW = "cmd_vel_raw"


# ---- good messages of the hovering UAV ------------------------------------------------------
def cloud(t):
    """A ring of returns 8 m away in the LiDAR frame (x y z intensity float32, ring uint16, as
    the sim), with two NaN points: no return, normal sensor data."""
    pts = [(8 * math.cos(a), 8 * math.sin(a), 0.0) for a in np.linspace(-3.1, 3.1, 90)]
    pts += [(NAN, NAN, NAN), (NAN, 1.0, 0.0)]
    msg = PointCloud2()
    msg.header.stamp, msg.header.frame_id = rospy.Time.from_sec(t), "velodyne"
    msg.height, msg.width = 1, len(pts)
    msg.fields = [PointField(n, 4 * i, PointField.FLOAT32, 1) for i, n in enumerate("xyz")]
    msg.fields += [
        PointField("intensity", 12, PointField.FLOAT32, 1),
        PointField("ring", 16, PointField.UINT16, 1),
    ]
    msg.is_bigendian, msg.point_step, msg.is_dense = False, 18, False
    msg.row_step = msg.point_step * msg.width
    msg.data = b"".join(struct.pack("<ffffH", x, y, z, 1.0, 0) for x, y, z in pts)
    return msg


def image(t):
    """32FC1 depth, 8 m everywhere but a NaN row and a 0 column: no return, normal data."""
    depth = np.full((64, 96), 8.0, np.float32)
    depth[10, :] = np.nan
    depth[:, 20] = 0.0
    msg = Image()
    msg.header.stamp = rospy.Time.from_sec(t)
    msg.header.frame_id = "camera_depth_optical_frame"
    msg.height, msg.width = depth.shape
    msg.encoding, msg.is_bigendian, msg.step = "32FC1", 0, 96 * 4
    msg.data = depth.tobytes()
    return msg


def transform(parent, child, z, t):
    msg = TransformStamped()
    msg.header.stamp, msg.header.frame_id, msg.child_frame_id = (
        rospy.Time.from_sec(t),
        parent,
        child,
    )
    msg.transform.translation.z = z
    msg.transform.rotation.w = 1.0
    return msg


def goal(x=10.0, frame="odom"):
    msg = PoseStamped()
    msg.header.frame_id = frame
    msg.pose.position.x, msg.pose.position.z = x, 1.5
    msg.pose.orientation.w = 1.0
    return msg


def scan(t, ranges):
    msg = LaserScan(ranges=ranges, range_min=0.1, range_max=10.0)
    msg.header.stamp, msg.header.frame_id = rospy.Time.from_sec(t), "base_link"
    msg.angle_increment = 2 * math.pi / 128
    msg.angle_min = -math.pi + msg.angle_increment / 2
    msg.angle_max = msg.angle_min + 127 * msg.angle_increment
    return msg


def twist(vx=0.0, vy=0.0, wz=0.0):
    return Twist(linear=Vector3(vx, vy, 0.0), angular=Vector3(0.0, 0.0, wz))


def mutated(make, change):
    def bad(t):
        msg = make(t)
        change(msg)
        return msg

    return bad


def set_fields(*fields):
    def change(msg):
        msg.fields = [PointField(n, o, d, c) for n, o, d, c in fields]

    return change


F32, F64 = PointField.FLOAT32, PointField.FLOAT64


def setattrs(path, value):
    def change(msg):
        *head, last = path.split(".")
        obj = msg
        for a in head:
            obj = getattr(obj, a)
        setattr(obj, last, value)

    return change


# ---- the bad-input cases: (what, message for stamp t) ---------------------------------------
CLOUD_DEFECTS = [
    (
        "no z (x, y, intensity)",
        set_fields(("x", 0, F32, 1), ("y", 4, F32, 1), ("intensity", 8, F32, 1)),
    ),
    (
        "x twice",
        set_fields(("x", 0, F32, 1), ("y", 4, F32, 1), ("z", 8, F32, 1), ("x", 12, F32, 1)),
    ),
    ("float64 x, y, z", set_fields(("x", 0, F64, 1), ("y", 8, F64, 1), ("z", 16, F64, 1))),
    ("x with count 3", set_fields(("x", 0, F32, 3), ("y", 4, F32, 1), ("z", 8, F32, 1))),
    ("z beyond point_step", set_fields(("x", 0, F32, 1), ("y", 4, F32, 1), ("z", 16, F32, 1))),
    ("point_step 0", setattrs("point_step", 0)),
    ("row_step < width * point_step", setattrs("row_step", 18 * 92 - 18)),
    ("data size mismatch", lambda m: setattr(m, "data", m.data[:-7])),
    ("big-endian", setattrs("is_bigendian", True)),
    ("empty frame_id", setattrs("header.frame_id", "")),
]
IMAGE_DEFECTS = [
    ("encoding rgb8", setattrs("encoding", "rgb8")),
    ("encoding 64FC1", setattrs("encoding", "64FC1")),
    ("step < width * 4", setattrs("step", 96 * 4 - 4)),
    ("data size mismatch", lambda m: setattr(m, "data", m.data[:-100])),
    (
        "zero size",
        lambda m: (setattr(m, "width", 0), setattr(m, "height", 0), setattr(m, "data", b"")),
    ),
    ("big-endian", setattrs("is_bigendian", 1)),
    ("empty frame_id", setattrs("header.frame_id", "")),
]
ODOM_DEFECTS = [
    ("NaN position", setattrs("pose.pose.position.x", NAN)),
    ("Inf twist", setattrs("twist.twist.linear.x", INF)),
    ("NaN orientation", setattrs("pose.pose.orientation.z", NAN)),
    ("non-unit quaternion (norm 0.5)", setattrs("pose.pose.orientation.w", 0.5)),
    ("frame map", setattrs("header.frame_id", "map")),
]
TWIST_DEFECTS = [
    ("NaN linear.x", twist(vx=NAN)),
    ("Inf angular.z", twist(wz=INF)),
    ("NaN linear.y", twist(vx=0.5, vy=NAN)),
]


def nodelet_list_service():
    """nodelet/NodeletList (the manager's ~list), which Debian ships for C++ only, built from
    its .srv with genpy (only built-in field types: the md5 is that of the two texts)."""
    path = os.path.join(rospkg.RosPack().get_path("nodelet"), "srv", "NodeletList.srv")
    request, response = (p.strip() for p in open(path).read().split("---"))

    class NodeletList:
        _type = "nodelet/NodeletList"
        _md5sum = hashlib.md5((request + response).encode()).hexdigest()
        _request_class = generate_dynamic("nodelet/NodeletListRequest", request + "\n")[
            "nodelet/NodeletListRequest"
        ]
        _response_class = generate_dynamic("nodelet/NodeletListResponse", response + "\n")[
            "nodelet/NodeletListResponse"
        ]

    return NodeletList


def finite(t):
    return all(
        math.isfinite(v)
        for v in (t.linear.x, t.linear.y, t.linear.z, t.angular.x, t.angular.y, t.angular.z)
    )


def is_zero(t):
    return (t.linear.x, t.linear.y, t.linear.z, t.angular.x, t.angular.y, t.angular.z) == (0,) * 6


class BadInputTest(unittest.TestCase):
    # ---- set-up -----------------------------------------------------------------------------
    @classmethod
    def setUpClass(cls):
        cls.cv = threading.Condition()
        cls.t = 100.0  # sim time of the last step
        cls.me = rospy.get_name()
        rospy.on_shutdown(cls.on_shutdown)
        cls.decisions, cls.status, cls.cmds = [], [], []
        cls.scans, cls.features = {}, {}  # stamp (ns) -> message, from the stack only
        cls.sim_episode, cls.sim_odom = [], {}
        cls.clock = rospy.Publisher("/clock", Clock, queue_size=10)
        cls.set_clock(cls.t)
        cls.tf = tf2_ros.TransformBroadcaster()
        cls.static_tf = tf2_ros.StaticTransformBroadcaster()
        cls.static_tf.sendTransform(transform("base_link", "velodyne", 0.1, cls.t))
        sim_ns = rospy.get_param("~sim_ns")
        # subscriber -> publishers it must reach (ours on scan_128 / depth_features included)
        subs = [
            (rospy.Subscriber(topic, kind, cb, callback_args=store), n)
            for topic, kind, cb, store, n in (
                ("decision_stats", DecisionStats, cls.record, cls.decisions, 1),
                ("safety_status", SafetyStatus, cls.record, cls.status, 1),
                ("cmd_vel", Twist, cls.record, cls.cmds, 1),
                (SCAN, LaserScan, cls.record_stamped, cls.scans, 2),
                (FEATURES, DepthFeatures, cls.record_stamped, cls.features, 2),
                (f"{sim_ns}/episode", EpisodeStatus, cls.record, cls.sim_episode, 1),
                (f"{sim_ns}/odom", Odometry, cls.record_stamped, cls.sim_odom, 1),
            )
        ]
        # topic -> publisher, with the nodes it must reach: the manager (one connection for all
        # its nodelets), the sim, and this test on the stack's output topics
        cls.pub, need = {}, {}
        for topic, kind, n, latch in (
            (CLOUD, PointCloud2, 1, False),
            (IMAGE, Image, 1, False),
            (ODOM, Odometry, 1, False),
            (GOAL, PoseStamped, 1, True),
            (SCAN, LaserScan, 2, False),
            (FEATURES, DepthFeatures, 2, False),
            (EPISODE, EpisodeStatus, 1, False),
            (CMD_RAW, Twist, 1, False),
            (f"{sim_ns}/cmd_vel", Twist, 1, False),
        ):
            cls.pub[topic] = rospy.Publisher(topic, kind, queue_size=10, latch=latch)
            need[topic] = n
        manager = rospy.get_param("~manager")
        rospy.wait_for_service(f"{manager}/list", timeout=60)
        cls.list_nodelets = rospy.ServiceProxy(
            f"{manager}/list", nodelet_list_service(), persistent=True
        )
        deadline = time.monotonic() + 60
        # Connected both ways before any output exists (the stack decides only once stepped), so
        # that every safety status and its cmd_vel reach this test.
        while True:
            missing = [k for k, n in need.items() if cls.pub[k].get_num_connections() < n]
            missing += [s.name for s, n in subs if s.get_num_connections() < n]
            if not missing:
                break
            assert time.monotonic() < deadline, f"never connected: {missing}"
            time.sleep(0.05)
        cls.pub[GOAL].publish(goal())
        cls.reference = None

    @classmethod
    def set_clock(cls, t):
        cls.clock.publish(Clock(clock=rospy.Time.from_sec(t)))

    @classmethod
    def record(cls, msg, store):
        with cls.cv:
            store.append(msg)
            cls.cv.notify_all()

    @classmethod
    def record_stamped(cls, msg, store):
        if msg._connection_header["callerid"] == cls.me:  # what this test injected
            return
        with cls.cv:
            store[msg.header.stamp.to_nsec()] = msg
            cls.cv.notify_all()

    @classmethod
    def on_shutdown(cls):
        with cls.cv:
            cls.cv.notify_all()

    def wait(self, condition, what, timeout=WAIT):
        with self.cv:
            self.cv.wait_for(lambda: condition() or rospy.is_shutdown(), timeout=timeout)
            ok = condition()
        # roslaunch shuts everything down when a required node (the manager) dies: fail now, while
        # the results can still be written, rather than be killed with an empty report.
        self.assertFalse(
            rospy.is_shutdown() and not ok, f"ROS shut down (a node died?) waiting for {what}"
        )
        self.assertTrue(ok, f"timed out after {timeout} s waiting for {what}")

    # ---- driving the stack ------------------------------------------------------------------
    def step(self, bad=None, withhold=()):
        """One step of sensor data stamped t = previous + DT: clock, tf, odom, cloud, image, all
        good but `withhold` (not sent) and `bad` = (topic, make(t)) (sent instead, or as well)."""
        type(self).t += DT
        t = self.t
        self.set_clock(t)
        self.tf.sendTransform(transform("odom", "base_link", 1.5, t))
        msgs = {ODOM: hover_odometry(t), CLOUD: cloud(t), IMAGE: image(t)}
        for topic in withhold:
            msgs.pop(topic)
        if bad:
            msgs[bad[0]] = bad[1](t)
        for topic, msg in msgs.items():
            self.pub[topic].publish(msg)
        return t

    def wait_outputs(self, t, what, scan=True, features=True, timeout=WAIT):
        """Waits for lidar_downsample's scan and depth_encoder's features of stamp t."""
        ns = rospy.Time.from_sec(t).to_nsec()
        if scan:
            self.wait(lambda: ns in self.scans, f"scan_128 of stamp {t} ({what})", timeout)
        if features:
            self.wait(lambda: ns in self.features, f"depth_features of stamp {t} ({what})", timeout)

    def good_step(self, what="good input", strict=True):
        """A good step; returns the decision of its stamp and the safety filter's answer to it,
        or (None, None) if the stack made no decision for it (e.g. a transform still missing).
        Not `strict`: a missing scan or features is such a step too (start-up)."""
        with self.cv:
            n_status = len(self.status)
        t = self.step()
        try:
            self.wait_outputs(t, what, timeout=WAIT if strict else 5.0)
        except AssertionError:
            if strict:
                raise
            return None, None
        ns = rospy.Time.from_sec(t).to_nsec()

        def decision():
            return next(
                (d for d in self.decisions if d.header.stamp.to_nsec() == ns and not d.stale), None
            )

        try:
            self.wait(lambda: decision() is not None, f"a decision of stamp {t}", timeout=5.0)
        except AssertionError:
            return None, None
        d = decision()
        # The safety filter's answer: the first status since this step that carries this command
        # (stamps cannot tell: the stack's command is the same at every step here).
        self.wait(
            lambda: any(s.requested == d.command for s in self.status[n_status:]),
            f"the safety filter's answer to the decision of stamp {t}",
        )
        with self.cv:
            s = next(s for s in self.status[n_status:] if s.requested == d.command)
        self.assertTrue(finite(s.applied), f"non-finite command {s.applied}")
        return d, s

    def is_reference(self, s):
        return s is not None and (
            abs(s.applied.linear.x - self.reference.linear.x) < 1e-5
            and abs(s.applied.angular.z - self.reference.angular.z) < 1e-5
        )

    def navigate(self, what, steps=12):
        """Good steps until the command is the reference; asserts it is within `steps`."""
        for _ in range(steps):
            _, s = self.good_step(what)
            if self.is_reference(s):
                return s
        self.fail(f"navigation did not resume within {steps} good steps after {what}")

    def steady(self, what, steps=4):
        """`steps` good steps, each decided with the reference command."""
        for k in range(steps):
            d, s = self.good_step(what)
            self.assertIsNotNone(d, f"no decision {k} after {what}")
            self.assertTrue(self.is_reference(s), f"command {s.applied} after {what}")

    def assert_alive(self, what):
        try:
            names = self.list_nodelets().nodelets
        except rospy.ServiceException as e:
            self.fail(f"the nodelet manager stopped answering after {what}: {e}")
        for n in NODELETS:
            self.assertIn(rospy.resolve_name(n), names, f"nodelet {n} is gone after {what}")

    def sync_cmds(self):
        """Waits until every safety status has its cmd_vel (one each, published together)."""
        self.wait(lambda: len(self.cmds) >= len(self.status), "cmd_vel of every safety status")
        with self.cv:
            self.assertTrue(all(finite(c) for c in self.cmds), "a non-finite cmd_vel")

    def bad_phase(self, topic, defects, withhold=(), scan=True, features=True):
        """Sends each defect on `topic` (one a step, around again until the UAV is stopped);
        asserts survival, no decision, zero commands; then recovery to the reference."""
        self.assertIsNotNone(self.reference, "no reference command (test_00 failed)")
        self.navigate(f"the start of the {topic} case")
        self.sync_cmds()
        with self.cv:
            i_dec, i_status, i_cmd = len(self.decisions), len(self.status), len(self.cmds)
        t_start = self.t + DT
        k, stopped = 0, False
        while k < len(defects) or not stopped:
            what, make = defects[k % len(defects)]
            what = f"{topic}: {what}"
            t = self.step(bad=(topic, make), withhold=withhold)
            # The inputs still good keep flowing through their nodelets.
            self.wait_outputs(t, what, scan=scan, features=features)
            self.assert_alive(what)
            with self.cv:
                stopped = any(s.applied == Twist() for s in self.status[i_status:])
            k += 1
            self.assertLess(k, len(defects) + 12, f"the UAV was not stopped during {topic}")
        self.sync_cmds()
        t_end = self.t
        with self.cv:
            decided = [
                d.header.stamp.to_sec()
                for d in self.decisions[i_dec:]
                if not d.stale and t_start <= d.header.stamp.to_sec() <= t_end
            ]
            applied = [s.applied for s in self.status[i_status:]]
            cmds = self.cmds[i_cmd:]
        self.assertEqual(decided, [], f"decisions on bad {topic} at these stamps")
        self.assertTrue(all(is_zero(a) for a in applied), f"non-zero command while {topic} bad")
        self.assertTrue(
            cmds and all(is_zero(c) for c in cmds), f"cmd_vel while {topic} bad: {cmds}"
        )
        self.recover(topic)

    def recover(self, what):
        """Good input again: every nodelet publishes for the stamp and the command is the
        reference (navigate's decision of that stamp)."""
        self.navigate(f"bad {what}")
        self.assert_alive(f"bad {what}")
        self.sync_cmds()

    # ---- cases ------------------------------------------------------------------------------
    def test_00_stack_navigates_on_good_input(self):
        """The reference: the command the stack settles on, finite and not zero."""
        last = None
        for _ in range(30):
            d, s = self.good_step("start-up", strict=False)
            if d is None:
                continue
            self.assertEqual(s.requested, d.command)
            if s.action == SafetyStatus.PASSED and last is not None and s.applied == last.applied:
                break
            last = s
        else:
            self.fail("the stack never settled on a command")
        self.assertFalse(is_zero(s.applied), "the reference command is zero")
        type(self).reference = s.applied
        self.sync_cmds()

    def test_01_bad_clouds(self):
        # The depth chain still runs; the policy has no scan of the step, the safety filter no
        # fresh cloud.
        self.bad_phase(CLOUD, [(w, mutated(cloud, c)) for w, c in CLOUD_DEFECTS], scan=False)

    def test_02_bad_depth_images(self):
        self.bad_phase(IMAGE, [(w, mutated(image, c)) for w, c in IMAGE_DEFECTS], features=False)

    def test_03_bad_odometry(self):
        self.bad_phase(ODOM, [(w, mutated(hover_odometry, c)) for w, c in ODOM_DEFECTS])

    def test_04_bad_scans(self):
        # Injected on scan_128 in place of lidar_downsample's (no cloud is sent).
        defects = [
            ("NaN range", lambda t: scan(t, [8.0] * 64 + [NAN] + [8.0] * 63)),
            ("Inf range", lambda t: scan(t, [INF] * 128)),
            ("64 ranges", lambda t: scan(t, [8.0] * 64)),
        ]
        self.bad_phase(SCAN, defects, withhold=(CLOUD,), scan=False)

    def test_05_bad_depth_features(self):
        # Injected on depth_features in place of depth_encoder's (no image is sent).
        model = next(iter(self.features.values())).model_id

        def feat(t, values, model_id=model):
            msg = DepthFeatures(model_id=model_id, features=values, frames_valid=4)
            msg.header.stamp = rospy.Time.from_sec(t)
            return msg

        defects = [
            ("NaN feature", lambda t: feat(t, [0.1] * 127 + [NAN])),
            ("another model", lambda t: feat(t, [0.1] * 128, "another_model")),
            ("64 features", lambda t: feat(t, [0.1] * 64)),
        ]
        self.bad_phase(FEATURES, defects, withhold=(IMAGE,), features=False)

    def test_06_bad_goals_are_dropped_and_the_old_goal_stays(self):
        self.navigate("the start of the goal case")
        for what, g in (("NaN goal", goal(x=NAN)), ("goal without frame", goal(frame=""))):
            self.pub[GOAL].publish(g)
            # Had the NaN goal been taken, the command would be zero (a non-finite action).
            self.steady(what)
            self.assert_alive(what)
        self.pub[GOAL].publish(goal())
        self.sync_cmds()

    def test_07_bad_episode_status(self):
        def status(outcome, stamp, arena=(0.0, 0.0, 0.0, 0.0)):
            msg = EpisodeStatus(outcome=outcome, step=0, arena=arena)
            msg.header.stamp, msg.header.frame_id = rospy.Time.from_sec(stamp), "odom"
            return msg

        for what, msg in (
            ("outcome 9", status(9, self.t)),
            ("zero stamp", status(0, 0.0)),
            ("inverted arena", status(0, self.t, (5.0, -5.0, 0.0, 1.0))),
            ("NaN arena", status(0, self.t, (NAN, 5.0, 0.0, 1.0))),
        ):
            self.pub[EPISODE].publish(msg)
            self.steady(f"episode: {what}")
            self.assert_alive(f"episode: {what}")

    def test_08_non_finite_raw_commands_become_zero(self):
        self.navigate("the start of the cmd_vel_raw case")
        self.sync_cmds()
        for what, cmd in TWIST_DEFECTS:
            with self.cv:
                n = len(self.status)
            self.pub[CMD_RAW].publish(cmd)
            self.wait(
                lambda n=n: any(not finite(s.requested) for s in self.status[n:]),
                f"the safety filter's answer to cmd_vel_raw {what}",
            )
            with self.cv:
                s = next(s for s in self.status[n:] if not finite(s.requested))
            self.assertEqual(s.action, SafetyStatus.STOPPED, what)
            self.assertTrue(is_zero(s.applied), f"{what} -> {s.applied}")
            self.assert_alive(f"cmd_vel_raw: {what}")
            self.sync_cmds()
            with self.cv:
                self.assertTrue(is_zero(self.cmds[-1]), f"cmd_vel after {what}: {self.cmds[-1]}")
        self.recover(CMD_RAW)

    def test_09_sim_steps_with_zero_on_non_finite_cmd_vel(self):
        pub = self.pub[f"{rospy.get_param('~sim_ns')}/cmd_vel"]
        self.wait(lambda: self.sim_episode, "the sim's first episode status")

        def command(cmd, what):
            """Sends `cmd`; returns the sim's odometry after the step it causes."""
            with self.cv:
                n = self.sim_episode[-1].step
            pub.publish(cmd)
            self.wait(lambda: self.sim_episode[-1].step == n + 1, f"the sim's step after {what}")
            ns = self.sim_episode[-1].header.stamp.to_nsec()
            self.wait(lambda: ns in self.sim_odom, f"the sim's odom after {what}")
            return self.sim_odom[ns].twist.twist

        for what, cmd in TWIST_DEFECTS:  # the UAV starts at rest, and a zero command keeps it so
            v = command(cmd, what)
            self.assertAlmostEqual(v.linear.x, 0.0, places=6, msg=what)
            self.assertAlmostEqual(v.angular.z, 0.0, places=6, msg=what)
        moving = command(twist(vx=1.0), "a good command").linear.x
        self.assertGreater(moving, 0.0)
        braking = command(twist(vx=NAN), "NaN while moving").linear.x
        self.assertLess(braking, moving, "a NaN command did not slow the UAV down")

    def test_10_time_running_backwards_resets_instead_of_wedging(self):
        """A looping bag: clock and stamps 30 s back. Without a reset, the policy would wait for
        stamps newer than its last decision and never decide again."""
        self.navigate("the start of the time-jump case")
        type(self).t -= 30.0
        self.navigate("time running 30 s backwards")
        self.assert_alive("time running backwards")


if __name__ == "__main__":
    rospy.init_node("test_bad_input")
    rostest.rosrun("uav_fusion_nav", "bad_input", BadInputTest)
