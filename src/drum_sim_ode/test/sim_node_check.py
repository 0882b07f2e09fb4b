#!/usr/bin/env python3
"""rostest of drum_sim: paused start, every topic at its rate, /clock monotone, hits windows tiling sim time,
a bad trajectory rejected with the node staying up, and two trials in a row without a restart."""

import json
import os
import subprocess
import threading
import time
import unittest

import rospkg
import rospy
import rostest
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import CameraInfo, Image, JointState
from tf2_msgs.msg import TFMessage
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from drum_msgs.msg import DrumHits, TrialDone

ARM = ["s0", "s1", "e0", "e1", "w0", "w1", "w2"]
JOINTS = [f"{side}_{j}" for side in ("left", "right") for j in ARM] + ["head_pan"]
MS = 1000000
TOPICS = [
    ("/clock", Clock),
    ("/joint_states", JointState),
    ("/head_camera/image_raw", Image),
    ("/head_camera/camera_info", CameraInfo),
    ("/tf", TFMessage),
    ("/tf_static", TFMessage),
    ("/drum/hits", DrumHits),
    ("/drum_sim/trial_done", TrialDone),
]


class Recorder:
    def __init__(self):
        self.lock = threading.Lock()
        self.msgs = {}
        self.subs = [rospy.Subscriber(t, c, self._cb, callback_args=t, queue_size=None) for t, c in TOPICS]

    def _cb(self, msg, topic):
        with self.lock:
            self.msgs.setdefault(topic, []).append(msg)

    def get(self, topic):
        with self.lock:
            return list(self.msgs.get(topic, []))

    def count(self):
        with self.lock:
            return sum(len(v) for k, v in self.msgs.items() if k != "/clock")

    def wait_done(self, n, timeout=60.0):
        """Wall-clock wait for the n-th TrialDone, then until every stream has stopped growing."""
        deadline = time.time() + timeout
        while time.time() < deadline and len(self.get("/drum_sim/trial_done")) < n:
            time.sleep(0.02)
        last, still = -1, 0
        while time.time() < deadline and still < 10:
            now = self.count()
            still = still + 1 if now == last else 0
            last = now
            time.sleep(0.05)
        return self.get("/drum_sim/trial_done")


def demo_trajectory(strokes):
    share = rospkg.RosPack().get_path("drum_description")
    out = subprocess.run(
        [
            "rosrun",
            "drum_sim_ode",
            "sim_bench",
            "trajectory",
            os.path.join(share, "urdf/drummer.urdf"),
            os.path.join(share, "config/kit.yaml"),
            os.path.join(share, "config/ready_pose.yaml"),
        ]
        + strokes,
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    data = json.loads(out)
    msg = JointTrajectory(joint_names=data["joint_names"])
    for p in data["points"]:
        point = JointTrajectoryPoint(
            positions=p["positions"], velocities=p["velocities"], accelerations=p["accelerations"]
        )
        point.time_from_start = rospy.Duration(0, p["time_from_start_ns"])
        msg.points.append(point)
    return msg


def stamps(msgs):
    return [m.header.stamp.to_nsec() for m in msgs]


class Scenario:
    """One run against the node, recorded: the paused start, a bad trajectory, trial 0 at once, trial 1 by an
    absolute stamp 0.2 s after the pause, and a trajectory stamped in the past. Each test reads what it needs."""

    def __init__(self):
        self.rec = rec = Recorder()
        pub = rospy.Publisher("/drum_sim/joint_trajectory", JointTrajectory, queue_size=10)
        deadline = time.time() + 20
        while time.time() < deadline and (pub.get_num_connections() == 0 or len(rec.get("/clock")) < 2):
            time.sleep(0.05)
        time.sleep(0.5)
        self.paused = {t: rec.get(t) for t in ("/clock", "/joint_states", "/drum/hits", "/tf_static")}

        bad = JointTrajectory(joint_names=["elbow"], points=[JointTrajectoryPoint(positions=[0.1])])
        bad.points[0].time_from_start = rospy.Duration(0.5)
        pub.publish(bad)
        self.done_bad = rec.wait_done(1, timeout=10)
        clocks_before = len(rec.get("/clock"))
        time.sleep(0.4)
        self.clocks_after_bad = (clocks_before, len(rec.get("/clock")))

        pub.publish(demo_trajectory(["SD:1.5", "HH:1.8"]))
        self.done_first = rec.wait_done(2)
        self.start2 = self.done_first[1].end.to_nsec() + 200 * MS if len(self.done_first) == 2 else None
        if self.start2 is not None:
            second = demo_trajectory(["SD:1.5"])
            second.header.stamp = rospy.Time(self.start2 // 10**9, self.start2 % 10**9)
            pub.publish(second)
        self.done = rec.wait_done(3)
        self.streams = {t: rec.get(t) for t, _ in TOPICS}

        past = demo_trajectory(["SD:1.5"])
        past.header.stamp = rospy.Time(0, 1000)
        pub.publish(past)
        self.done_past = rec.wait_done(4, timeout=10)


class SimNode(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.scenario = Scenario()

    def check_every(self, values, period, end, what, start=0):
        expected = list(range(start, end + 1, period))
        self.assertEqual(values, expected, f"{what}: not every {period / MS} ms from {start / 1e9} s to {end / 1e9} s")

    def trials(self):
        done = self.scenario.done
        self.assertEqual(len(done), 3, "no trial_done for both trials")
        return done[1], done[2]

    def test_every_thread_of_the_node_runs_as_a_batch_job(self):
        import xmlrpc.client

        import rosgraph

        uri = rosgraph.Master("/sim_check").lookupNode("/drum_sim")
        pid = xmlrpc.client.ServerProxy(uri).getPid("/sim_check")[2]
        threads = [int(t) for t in os.listdir(f"/proc/{pid}/task")]
        self.assertGreater(len(threads), 2, "roscpp's threads are missing")
        self.assertEqual({os.sched_getscheduler(t) for t in threads}, {os.SCHED_BATCH})

    def test_paused_at_zero_clock_repeats_and_nothing_moves(self):
        clocks = self.scenario.paused["/clock"]
        self.assertGreaterEqual(len(clocks), 3, "/clock is not repeated while paused")
        self.assertTrue(all(c.clock.to_nsec() == 0 for c in clocks))
        self.assertEqual(self.scenario.paused["/joint_states"], [])
        self.assertEqual(self.scenario.paused["/drum/hits"], [])

    def test_tf_static_is_latched_with_the_kit_and_the_camera(self):
        static = self.scenario.paused["/tf_static"]
        self.assertTrue(static, "/tf_static is not latched")
        frames = {t.child_frame_id for t in static[0].transforms}
        self.assertTrue({"drum_SD", "drum_HH", "head_camera_optical", "left_stick_tip"} <= frames, frames)

    def test_a_bad_trajectory_is_refused_with_its_reason(self):
        done = self.scenario.done_bad
        self.assertEqual(len(done), 1)
        self.assertFalse(done[0].ok)
        self.assertIn("unknown joint 'elbow'", done[0].message)

    def test_the_node_runs_on_after_a_bad_trajectory(self):
        before, after = self.scenario.clocks_after_bad
        self.assertGreater(after, before, "the node stopped after a bad trajectory")

    def test_the_first_trial_starts_at_once(self):
        first, _ = self.trials()
        self.assertTrue(first.ok, first.message)
        self.assertEqual((first.trial, first.start.to_nsec(), first.hits), (0, 0, 2))
        self.assertEqual(first.end.to_nsec() % (10 * MS), 0)

    def test_the_second_trial_starts_at_its_stamp(self):
        _, second = self.trials()
        self.assertTrue(second.ok, second.message)
        self.assertEqual((second.trial, second.start.to_nsec(), second.hits), (1, self.scenario.start2, 1))

    def test_joint_states_every_5_ms_without_gap_or_repeat(self):
        end = self.trials()[1].end.to_nsec()
        states = self.scenario.streams["/joint_states"]
        self.check_every(stamps(states), 5 * MS, end, "/joint_states")
        self.assertEqual(list(states[0].name), JOINTS)
        self.assertTrue(all(len(s.position) == len(s.velocity) == len(s.effort) == 15 for s in states))

    def test_images_every_20_ms_at_the_configured_size(self):
        end = self.trials()[1].end.to_nsec()
        images = self.scenario.streams["/head_camera/image_raw"]
        self.check_every(stamps(images), 20 * MS, end, "/head_camera/image_raw")
        # One parameter sets the image size (sim.test sets camera/size to the original's 50).
        size = rospy.get_param("/drum_sim/camera/size")
        self.assertEqual(
            (images[0].width, images[0].height, images[0].encoding, images[0].step), (size, size, "rgb8", 3 * size)
        )
        self.assertEqual(len(images[0].data), size * size * 3)

    def test_camera_info_every_20_ms_in_the_optical_frame(self):
        end = self.trials()[1].end.to_nsec()
        infos = self.scenario.streams["/head_camera/camera_info"]
        self.check_every(stamps(infos), 20 * MS, end, "/head_camera/camera_info")
        self.assertEqual(infos[0].header.frame_id, "head_camera_optical")
        size = rospy.get_param("/drum_sim/camera/size")
        self.assertAlmostEqual(infos[0].K[2], (size - 1) / 2)

    def test_tf_every_20_ms_with_the_arms(self):
        end = self.trials()[1].end.to_nsec()
        tfs = self.scenario.streams["/tf"]
        self.check_every([m.transforms[0].header.stamp.to_nsec() for m in tfs], 20 * MS, end, "/tf")
        self.assertIn("right_wrist", {t.child_frame_id for t in tfs[0].transforms})

    def test_clock_never_goes_back_and_ticks_on_its_grid(self):
        # Ticks at clock_rate while time runs, besides where a trial starts and ends (rospy's own /clock
        # subscriber in this process keeps one message queued, so not every tick reaches this checker).
        end = self.trials()[1].end.to_nsec()
        clock = [c.clock.to_nsec() for c in self.scenario.streams["/clock"]]
        self.assertEqual(clock, sorted(clock), "/clock went backwards")
        period = round(1e9 / rospy.get_param("/drum_sim/clock_rate"))
        edges_of_trials = {t for d in self.scenario.done for t in (d.start.to_nsec(), d.end.to_nsec())}
        off_grid = sorted({c for c in clock if c % period and c not in edges_of_trials})
        self.assertEqual(off_grid, [], f"/clock off its {period / MS:g} ms grid")
        self.assertEqual(clock[-1], end)

    def test_hits_windows_tile_sim_time_with_every_hit_inside(self):
        end = self.trials()[1].end.to_nsec()
        windows = self.scenario.streams["/drum/hits"]
        edges = [(w.window_start.to_nsec(), w.window_end.to_nsec()) for w in windows]
        self.assertEqual(edges, [(k, k + 10 * MS) for k in range(0, end, 10 * MS)])
        for w in windows:
            for h in w.hits:
                self.assertTrue(w.window_start <= h.stamp < w.window_end)

    def test_every_stroke_hits_its_drum_with_its_stick(self):
        self.trials()
        hits = [h for w in self.scenario.streams["/drum/hits"] for h in w.hits]
        self.assertEqual([(h.drum, h.stick) for h in hits], [("SD", "right"), ("HH", "left"), ("SD", "right")])
        self.assertTrue(all(h.speed > 0.1 for h in hits))

    def test_a_trajectory_stamped_in_the_past_is_refused(self):
        done = self.scenario.done_past
        self.assertEqual(len(done), 4)
        self.assertFalse(done[3].ok)
        self.assertIn("past", done[3].message)


if __name__ == "__main__":
    rospy.init_node("sim_node_check")
    rostest.rosrun("drum_sim_ode", "sim_node", SimNode)
