"""Code shared by the nodelet rostests (imported, not run: not a test of its own): waiting, and
the messages several of them send.

Every wait has a deadline and polls a condition; none is a fixed sleep standing in for one.
"""

import time

import rospy
from nav_msgs.msg import Odometry

POLL_S = 0.05  # s of wall time between two looks at a condition


def wait_connected(publishers=(), subscribers=(), node=None, timeout_s=30.0, tick=None):
    """Waits until both directions between the test and the nodelet under test are connected.

    Each of `publishers` has a subscriber (the node named `node`, e.g. "/manager", when given:
    needed for topics other nodes subscribe as well, such as /clock), and each of `subscribers`
    has a publisher connected, so neither the test's first message nor the nodelet's first answer
    is lost. `tick`, if given, is called on each poll (e.g. to publish /clock so a sim-time node
    gets going). Raises AssertionError naming the topics still unconnected at the deadline.
    """
    deadline = time.monotonic() + timeout_s
    while True:
        missing = [
            f"{p.resolved_name} (no subscriber{' ' + node if node else ''})"
            for p in publishers
            if not (p.impl.has_connection(node) if node else p.get_num_connections() > 0)
        ]
        missing += [
            f"{s.resolved_name} (no publisher)" for s in subscribers if s.get_num_connections() == 0
        ]
        if not missing:
            return
        if time.monotonic() > deadline:
            raise AssertionError(f"not connected after {timeout_s:.0f} s: {', '.join(missing)}")
        if tick:
            tick()
        time.sleep(POLL_S)


def wait_until(cv, predicate, timeout_s, tick=None, tick_period_s=0.1):
    """Waits on the threading.Condition `cv` until `predicate()` (called with `cv` held) is
    truthy, and returns its value; None at the deadline. `tick`, if given, is called without `cv`
    held, at most once every `tick_period_s` (e.g. to run the sim clock on while waiting)."""
    deadline = time.monotonic() + timeout_s
    next_tick = time.monotonic()
    while True:
        with cv:
            value = predicate()
            if value:
                return value
            now = time.monotonic()
            if now > deadline:
                return None
            if not tick or now < next_tick:
                cv.wait(min(POLL_S, max(0.0, deadline - now)))
                continue
        tick()
        next_tick = time.monotonic() + tick_period_s


def hover_odometry(t, v_mps=0.0):
    """Odometry at time t (s): base_link 1.5 m above odom's origin, level, v_mps forward."""
    msg = Odometry()
    msg.header.stamp, msg.header.frame_id = rospy.Time.from_sec(t), "odom"
    msg.child_frame_id = "base_link"
    msg.pose.pose.position.z = 1.5
    msg.pose.pose.orientation.w = 1.0
    msg.twist.twist.linear.x = v_mps
    return msg
