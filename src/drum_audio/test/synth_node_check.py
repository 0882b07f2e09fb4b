#!/usr/bin/env python3
"""rostest: drum_synth turns DrumHits windows into AudioChunks of exactly their span of sim time.

(Named *_check.py, not test_*.py: pytest must not collect it; rostest runs it.)
"""

import csv
import io
import os
import subprocess
import tempfile
import time
import unittest

import numpy as np
import rospy
import rostest
import soundfile

from drum_msgs.msg import AudioChunk, DrumHit, DrumHits

RATE = 44100
WINDOW_NS = 10_000_000


def sample_at(ns: int) -> int:
    """round(t * rate) from integer nanoseconds, halves up: the contract's rule."""
    return (ns * RATE + 500_000_000) // 1_000_000_000


def stamp(ns: int) -> rospy.Time:
    return rospy.Time(ns // 1_000_000_000, ns % 1_000_000_000)


class Stream:
    """The hits publisher and the audio subscriber of one drum_synth."""

    def __init__(self, ns: str) -> None:
        self.chunks = []
        self.pub = rospy.Publisher(f"/{ns}/drum/hits", DrumHits, queue_size=None)
        self.sub = rospy.Subscriber(f"/{ns}/drum/audio", AudioChunk, self.chunks.append, queue_size=None)
        deadline = time.monotonic() + 30.0
        while time.monotonic() < deadline and (
            self.pub.get_num_connections() == 0 or self.sub.get_num_connections() == 0
        ):
            time.sleep(0.05)
        assert self.pub.get_num_connections() > 0, f"no drum_synth subscribes /{ns}/drum/hits"
        time.sleep(0.2)

    def send(self, start_ns: int, end_ns: int, hits=()) -> None:
        msg = DrumHits()
        msg.header.stamp = stamp(end_ns)
        msg.window_start = stamp(start_ns)
        msg.window_end = stamp(end_ns)
        for drum, ns, speed in hits:
            msg.hits.append(DrumHit(stamp=stamp(ns), drum=drum, stick="left", speed=speed))
        self.pub.publish(msg)

    def wait_for(self, count: int, timeout: float = 60.0) -> list:
        deadline = time.monotonic() + timeout
        while len(self.chunks) < count and time.monotonic() < deadline:
            time.sleep(0.02)
        return self.chunks


class SynthNode(unittest.TestCase):
    def check_chunk(self, chunk: AudioChunk, start_ns: int, end_ns: int) -> None:
        self.assertEqual(chunk.sample_rate, RATE)
        self.assertEqual(chunk.first_sample, sample_at(start_ns))
        self.assertEqual(len(chunk.samples), sample_at(end_ns) - sample_at(start_ns))
        # header.stamp: the time of the first sample, rounded to the nanosecond.
        self.assertEqual(chunk.header.stamp.to_nsec(), (chunk.first_sample * 10**9 + RATE // 2) // RATE)

    def test_onsets_are_sample_exact_and_the_stream_gap_free(self) -> None:
        stream = Stream("quiet")
        # Hits far apart (each rings out to exact silence), at a fractional time, on the last nanosecond of
        # a window, half a sample past one, and exactly on a window's start.
        hits = [
            ("SD", 123_456_700, 1.2),
            ("HH", 1_499_999_999, 0.8),
            ("T1", 2_000_011_338, 1.5),
            ("T2", 4_000_000_000, 0.5),
        ]
        windows = 500
        for k in range(windows):
            start, end = k * WINDOW_NS, (k + 1) * WINDOW_NS
            stream.send(start, end, [h for h in hits if start <= h[1] < end])
        chunks = stream.wait_for(windows)
        self.assertEqual(len(chunks), windows)
        for k, chunk in enumerate(chunks):
            self.check_chunk(chunk, k * WINDOW_NS, (k + 1) * WINDOW_NS)
            if k:
                self.assertEqual(chunk.first_sample, chunks[k - 1].first_sample + len(chunks[k - 1].samples))
        audio = np.concatenate([np.asarray(c.samples, dtype=np.float32) for c in chunks])
        self.assertEqual(len(audio), 5 * RATE)
        nonzero = np.flatnonzero(audio)
        onsets = [int(nonzero[0])] + [
            int(nonzero[i]) for i in range(1, len(nonzero)) if nonzero[i] - nonzero[i - 1] > RATE // 10
        ]
        self.assertEqual(onsets, [sample_at(ns) for _, ns, _ in hits])
        self.assertLessEqual(float(np.max(np.abs(audio))), 1.0)

    def test_window_by_window_equals_synth_score(self) -> None:
        # The replay promise: a tab's hits through the node give synth_score's samples, bit for bit. These hits
        # carry no contact point, so the node strikes each drum's centre: synth_score must too (--radius 0).
        tab = os.path.join(rospy.get_param("~fixtures"), "short_groove.tab")
        with tempfile.TemporaryDirectory() as tmp:
            wav = os.path.join(tmp, "score.wav")
            out = subprocess.run(
                ["rosrun", "drum_audio", "synth_score", tab, wav, "--hits", "--radius", "0"],
                check=True,
                capture_output=True,
                text=True,
            ).stdout
            expected, rate = soundfile.read(wav, dtype="float32")
        self.assertEqual(rate, RATE)
        hits = [(row[1], int(row[0]), float(row[3])) for row in csv.reader(io.StringIO(out))]
        self.assertGreater(len(hits), 10)
        windows = -(-len(expected) // 441)
        stream = Stream("replay")
        for k in range(windows):
            start, end = k * WINDOW_NS, (k + 1) * WINDOW_NS
            stream.send(start, end, [h for h in hits if start <= h[1] < end])
        chunks = stream.wait_for(windows)
        self.assertEqual(len(chunks), windows)
        audio = np.concatenate([np.asarray(c.samples, dtype=np.float32) for c in chunks])[: len(expected)]
        self.assertTrue(
            np.array_equal(audio, expected),
            f"differs at {np.flatnonzero(audio != expected)[:5]} of {len(expected)} samples",
        )

    def test_gaps_are_filled_and_time_going_back_restarts(self) -> None:
        stream = Stream("gaps")
        for k in range(50):  # 0 .. 0.5 s, a snare at 0.45 s, and a hit on a drum the kit does not have
            start, end = k * WINDOW_NS, (k + 1) * WINDOW_NS
            stream.send(start, end, [("SD", 450_000_000, 1.0), ("BD", 450_000_000, 1.0)] if k == 45 else [])
        stream.send(600_000_000, 610_000_000)  # 100 ms missing
        stream.send(610_000_000, 620_000_000)
        stream.send(300_000_000, 310_000_000)  # back in time
        stream.send(310_000_000, 320_000_000)
        chunks = stream.wait_for(55)
        self.assertEqual(len(chunks), 55)
        # The gap came as one chunk of the synth's own output (the snare still rings in it) ...
        gap = chunks[50]
        self.check_chunk(gap, 500_000_000, 600_000_000)
        self.assertGreater(float(np.max(np.abs(gap.samples))), 1e-3)
        self.check_chunk(chunks[51], 600_000_000, 610_000_000)
        for k in range(1, 53):
            self.assertEqual(chunks[k].first_sample, chunks[k - 1].first_sample + len(chunks[k - 1].samples))
        # ... and after time went back, the stream starts again at the new window and continues from there.
        self.check_chunk(chunks[53], 300_000_000, 310_000_000)
        self.check_chunk(chunks[54], 310_000_000, 320_000_000)

    def test_a_synth_waiting_for_its_recorder_subscribes_to_the_hits_once_the_recorder_is_connected(self) -> None:
        pub = rospy.Publisher("/waiting/drum/hits", DrumHits, queue_size=None)
        time.sleep(1.0)
        self.assertEqual(pub.get_num_connections(), 0, "the synth subscribed before its audio had its recorder")
        chunks = []
        rospy.Subscriber("/waiting/drum/audio", AudioChunk, chunks.append, queue_size=None)
        deadline = time.monotonic() + 30.0
        while pub.get_num_connections() == 0 and time.monotonic() < deadline:
            time.sleep(0.02)
        self.assertGreater(pub.get_num_connections(), 0, "the synth never subscribed to the hits")
        time.sleep(0.2)
        msg = DrumHits(window_start=stamp(0), window_end=stamp(WINDOW_NS))
        msg.header.stamp = msg.window_end
        pub.publish(msg)
        while not chunks and time.monotonic() < deadline:
            time.sleep(0.02)
        self.assertEqual([c.first_sample for c in chunks], [0], "the first chunk did not reach the recorder")


if __name__ == "__main__":
    rospy.init_node("synth_node_check")
    rostest.rosrun("drum_audio", "synth_node", SynthNode)
