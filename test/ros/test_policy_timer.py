#!/usr/bin/python3
"""rostest: the policy nodelet in decision_mode timer decides every decision period (0.4 s of
sim time, the manifest's) on the latest inputs, however far apart their stamps, never twice on
the same inputs, and not at all once one input is stale: the watchdog then sends zero.

The test drives /clock in steps of 0.1 s; a decision carries the newest stamp of its inputs.
"""

import rospy
import rostest

from rostest_helpers import wait_until
from test_policy_nodelet import WAIT_S, PolicyHarness


class PolicyTimerTest(PolicyHarness):
    def run_clock(self, t0, t1, each=None):
        """Advances the clock from t0 to t1 in 0.1 s steps (tick_from's), each seen by the
        nodelet's timer; `each(t)`, if given, runs after each step. Returns the last time."""
        tick = self.tick_from(t0)
        while tick.t[0] < t1 - 1e-9:
            tick()
            if each:
                each(tick.t[0])
            with self.cv:  # a wall-clock moment for the timer callback between two steps
                self.cv.wait(0.05)
        return tick.t[0]

    def decided(self, since=0):
        with self.cv:
            return [s for s in self.stats[since:] if not s.stale]

    def test_1_decides_on_the_latest_inputs_once_per_period(self):
        # 0.2 s between the scan and the odometry: no set in sync mode (tolerance 0.05 s). Each
        # tick sends a new such set at the new clock time, so whenever the nodelet's timer fires
        # (its phase and a loaded machine's delivery delay are not the test's), the latest set is
        # fresh (0.2 s < stale_timeout_s 0.5 s).
        sent = []

        def tick_and_send():
            t = round((sent[-1] if sent else 1.0) + 0.1, 6)
            self.send_spread(t - 0.2, t - 0.1, t)
            sent.append(t)

        def decided_on_a_set():
            return [d for t in sent for d in self.decisions_of(rospy.Time.from_sec(t))]

        d = wait_until(self.cv, decided_on_a_set, WAIT_S, tick_and_send)
        self.assertTrue(d, "no decision on inputs 0.2 s apart")
        self.assertFalse(d[0].stale)
        # the clock runs on for a second with no new input: the timer fires about twice more, but
        # decides at most once more (on the newest set, if still fresh and not yet decided) and
        # never twice on the same set
        n = len(self.decided())
        self.run_clock(sent[-1], sent[-1] + 1.0)
        self.assertLessEqual(len(self.decided()) - n, 1, "decided again on unchanged inputs")
        for t in sent:
            self.assertLessEqual(len(self.decisions_of(rospy.Time.from_sec(t))), 1, f"set of {t}")

    def test_2_a_stale_input_means_no_decision_and_the_watchdog_stops(self):
        # scan and odometry keep coming every 0.1 s, the depth features stop at t = 5.0
        with self.cv:
            n = len(self.stats)
        self.send(5.0)

        def scan_and_odom(t):
            self.scan.publish(self.inputs(t)[0])
            self.odom.publish(self.inputs(t)[2])

        t = self.run_clock(5.0, 7.0, scan_and_odom)
        got = wait_until(
            self.cv, lambda: [s for s in self.stats[n:] if s.stale], WAIT_S, self.tick_from(t)
        )
        self.assertTrue(got, "no zero command from the watchdog")
        self.assertEqual((got[0].command.linear.x, got[0].command.angular.z), (0.0, 0.0))
        decided = [s.header.stamp.to_sec() for s in self.decided(n)]
        self.assertTrue(decided, "no decision while every input was fresh")
        # none once the features were older than stale_timeout_s (0.5 s) at the timer's tick
        self.assertLessEqual(max(decided), 5.5 + 1e-6, f"decided on stale features: {decided}")

    def tick_from(self, t0):
        """A tick for wait_until: the clock 0.1 s on from t0 at each call (its time in .t[0])."""
        t = [t0]

        def tick():
            t[0] = round(t[0] + 0.1, 6)
            self.set_time(t[0])

        tick.t = t
        return tick


if __name__ == "__main__":
    rospy.init_node("test_policy_timer")
    rostest.rosrun("uav_fusion_nav", "policy_timer", PolicyTimerTest)
