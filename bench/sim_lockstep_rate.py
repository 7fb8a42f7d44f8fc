#!/usr/bin/python3
"""Benchmark (not a test): decision steps per second of the ROS sim nodelet in lockstep, driven by
a trivial responder that answers every EpisodeStatus with a cmd_vel at once.

Run (with the workspace sourced):
    roslaunch uav_fusion_nav sim.launch scenario:=training &
    bench/sim_lockstep_rate.py --seconds 10
The figure includes publishing every sensor topic (PointCloud2, depth image, tf, ...) and one
round trip through the ROS master-less TCP transport per decision.
"""

import argparse
import threading
import time

import rospy
from geometry_msgs.msg import Twist
from uav_fusion_nav.msg import EpisodeStatus


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seconds", type=float, default=10.0, help="wall seconds to measure")
    parser.add_argument("--ns", default="/uav", help="namespace of the sim's topics")
    args = parser.parse_args()
    rospy.init_node("sim_lockstep_rate", anonymous=True)
    pub = rospy.Publisher(f"{args.ns}/cmd_vel", Twist, queue_size=1, tcp_nodelay=True)
    count = [0]
    lock = threading.Lock()

    def on_status(_msg: EpisodeStatus) -> None:
        with lock:
            count[0] += 1
        cmd = Twist()
        cmd.linear.x = 1.0
        pub.publish(cmd)

    rospy.Subscriber(f"{args.ns}/episode", EpisodeStatus, on_status, tcp_nodelay=True)
    while pub.get_num_connections() == 0:
        time.sleep(0.05)
    pub.publish(Twist())  # kick off the loop
    time.sleep(1.0)  # warm-up
    with lock:
        start = count[0]
    t0 = time.monotonic()
    time.sleep(args.seconds)
    with lock:
        n = count[0] - start
    dt = time.monotonic() - t0
    print(
        f"sim nodelet lockstep with a trivial responder: {n / dt:.0f} decision steps/s "
        f"({n} in {dt:.1f} s)"
    )
    print(
        "reproduce: roslaunch uav_fusion_nav sim.launch & bench/sim_lockstep_rate.py "
        f"--seconds {args.seconds:g}"
    )


if __name__ == "__main__":
    main()
