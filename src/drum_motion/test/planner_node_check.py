#!/usr/bin/env python3
"""rostest helper (not a pytest file): drives drum_planner as the simulator would.

It holds /clock paused, subscribes to /drum_sim/joint_trajectory, and checks the start-up tab's
trajectory and score, the play service (bad tab and infeasible tab: refused, nothing published; good
tab), that a node given a bad tab exits 1 before publishing, and that a late subscriber still gets the
last trajectory.
"""

import os
import subprocess
import tempfile
import threading
import time
import unittest

import rosgraph_msgs.msg
import rospy
import rostest
from trajectory_msgs.msg import JointTrajectory

from drum_msgs.msg import Score
from drum_msgs.srv import PlayTab

JOINTS = [f"{side}_{j}" for side in ("left", "right") for j in ("s0", "s1", "e0", "e1", "w0", "w1", "w2")]


class PausedClock:
    """Publishes one sim time over and over at a low wall rate, as the paused simulator does."""

    def __init__(self, seconds: float):
        self.time = rospy.Time.from_sec(seconds)
        self.pub = rospy.Publisher("/clock", rosgraph_msgs.msg.Clock, queue_size=1)
        self.running = True
        threading.Thread(target=self._run, daemon=True).start()

    def _run(self):
        while self.running and not rospy.is_shutdown():
            self.pub.publish(rosgraph_msgs.msg.Clock(clock=self.time))
            time.sleep(0.05)


class PlannerNodeTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("planner_node_check")
        cls.clock = PausedClock(12.5)
        cls.trajectories = []
        cls.lock = threading.Lock()
        cls.scores = 0
        cls.sub = rospy.Subscriber("/drum_sim/joint_trajectory", JointTrajectory, cls._on_trajectory, queue_size=10)
        cls.score_sub = rospy.Subscriber("/drum/score", Score, cls._on_score, queue_size=10)

    @classmethod
    def _on_trajectory(cls, msg):
        with cls.lock:
            cls.trajectories.append(msg)

    @classmethod
    def _on_score(cls, msg):
        with cls.lock:
            cls.scores += 1

    def published(self):
        with self.lock:
            return len(self.trajectories), self.scores

    def refuse(self, tab_text, source):
        """The play service's answer to a tab it must refuse, after checking that the refusal published nothing:
        a simulator given half a refusal would play a stale or partial trajectory."""
        # The start-up tab's trajectory and (latched) score first, so that a late one is not taken for a leak.
        deadline = time.time() + 30.0
        while min(self.published()) < 1 and time.time() < deadline:
            time.sleep(0.02)
        before = self.published()
        self.assertGreaterEqual(min(before), 1, "the start-up tab's trajectory and score never arrived")
        answer = self.service()(tab_text=tab_text, source=source)
        self.assertFalse(answer.ok)
        time.sleep(1.0)  # longer than a publication takes to arrive on 127.0.0.1
        self.assertEqual(
            self.published(),
            before,
            f"{source}: (trajectories, scores) received changed after the refusal: {answer.message}",
        )
        return answer

    def wait_for_trajectories(self, count, timeout=30.0):
        deadline = time.time() + timeout
        while time.time() < deadline:
            with self.lock:
                if len(self.trajectories) >= count:
                    return self.trajectories[count - 1]
            time.sleep(0.02)
        self.fail(f"no trajectory number {count} on /drum_sim/joint_trajectory")

    def check_trajectory(self, msg, start):
        self.assertEqual(msg.joint_names, JOINTS)
        self.assertAlmostEqual(msg.header.stamp.to_sec(), start, places=6)
        self.assertGreater(len(msg.points), 100)
        previous = -1.0
        for p in msg.points:
            self.assertEqual(len(p.positions), 14)
            self.assertEqual(len(p.velocities), 14)
            self.assertEqual(len(p.accelerations), 14)
            t = p.time_from_start.to_sec()
            self.assertGreater(t, previous)
            self.assertLessEqual(t - max(previous, 0.0), 1.25 * 0.005 + 1e-6)  # sample_period, or a waypoint
            previous = t
        ready = [rospy.get_param(f"/ready_pose/{j}") for j in JOINTS]
        for point in (msg.points[0], msg.points[-1]):
            for q, r, v in zip(point.positions, ready, point.velocities):
                self.assertAlmostEqual(q, r, places=6)
                self.assertAlmostEqual(v, 0.0, places=9)

    def test_1_startup_tab_is_published_at_the_paused_time(self):
        msg = self.wait_for_trajectories(1)
        self.check_trajectory(msg, 12.5)
        score = rospy.wait_for_message("/drum/score", Score, timeout=10.0)  # latched
        self.assertAlmostEqual(score.header.stamp.to_sec(), 12.5, places=6)
        self.assertEqual(score.title, "Startup")
        self.assertEqual(
            [(b.drum, b.stick) for b in score.beats], [("HH", "left"), ("SD", "right"), ("HH", "left"), ("SD", "right")]
        )
        self.assertEqual([round(b.stamp.to_sec(), 6) for b in score.beats], [13.5, 14.5, 15.5, 16.5])

    def test_2_service_reports_a_bad_tab_verbatim(self):
        answer = self.refuse("tempo: 100\ngrid: 4\nSD|--q-|\n", "bad.tab")
        self.assertEqual(answer.message, "bad.tab:3:6: unknown cell 'q' (- rest, x/o hit, X/O accent, g ghost)")

    def test_3_service_names_an_infeasible_beat_and_publishes_nothing(self):
        # 32nd notes at 120 on one stick: 16 a second, faster than the arm
        answer = self.refuse("title: fast\ntempo: 120\ngrid: 8\nHH|xxxx|\n", "fast.tab")
        self.assertRegex(answer.message, r"^fast\.tab:4:5: beat 2, HH at 1\.06[23] s, left stick: needs ")

    def test_4_service_plays_a_good_tab_at_the_new_paused_time(self):
        with self.lock:
            before = len(self.trajectories)
        self.clock.time = rospy.Time.from_sec(20.0)
        time.sleep(0.3)
        play = self.service()
        answer = play(tab_text="title: t\ntempo: 60\ngrid: 1\nSD|x-x-|\n", source="good.tab")
        self.assertTrue(answer.ok, answer.message)
        self.assertAlmostEqual(answer.start.to_sec(), 20.0, places=6)
        msg = self.wait_for_trajectories(before + 1)
        self.check_trajectory(msg, 20.0)
        self.assertAlmostEqual(msg.points[-1].time_from_start.to_sec(), answer.duration, places=6)
        score = rospy.wait_for_message("/drum/score", Score, timeout=10.0)
        self.assertEqual([b.stamp.to_sec() for b in score.beats], [21.0, 23.0])

    def test_5_a_bad_startup_tab_exits_before_publishing(self):
        with tempfile.NamedTemporaryFile("w", suffix=".tab", delete=False) as f:
            f.write("title: broken\ntempo: 100\ngrid: 4\nBD|x---|\n")
        try:
            run = subprocess.run(
                ["rosrun", "drum_motion", "drum_planner", "__name:=bad_planner", f"_tab:={f.name}"],
                capture_output=True,
                text=True,
                timeout=60,
                env=os.environ.copy(),
            )
        finally:
            os.unlink(f.name)
        self.assertEqual(run.returncode, 1, run.stdout + run.stderr)
        self.assertIn(f"{f.name}:4:1: unknown instrument 'BD'", run.stderr + run.stdout)

    def test_6_a_simulator_subscribing_late_still_gets_the_trajectory(self):
        # Latched: a simulator whose subscription connects after the planner published (its /clock can reach
        # the planner first) still gets the last trajectory. This test plays its own tab, so that it holds
        # whatever ran before it.
        with self.lock:
            before = len(self.trajectories)
        answer = self.service()(tab_text="title: late\ntempo: 60\ngrid: 1\nHH|x-x-|\n", source="late.tab")
        self.assertTrue(answer.ok, answer.message)
        self.wait_for_trajectories(before + 1)
        msg = rospy.wait_for_message("/drum_sim/joint_trajectory", JointTrajectory, timeout=10.0)
        self.check_trajectory(msg, answer.start.to_sec())
        self.assertAlmostEqual(msg.points[-1].time_from_start.to_sec(), answer.duration, places=6)

    def service(self):
        rospy.wait_for_service("/drum_planner/play", timeout=30.0)
        return rospy.ServiceProxy("/drum_planner/play", PlayTab)


if __name__ == "__main__":
    rostest.rosrun("drum_motion", "planner_node", PlannerNodeTest)
