#!/usr/bin/env python3
"""rostest: /drum_kit/markers (latched) holds one cylinder per drum of kit.yaml, with its position, radius and colour,
and a hit on /drum/hits flashes its drum on /drum_kit/hit_markers. kit.yaml is read here with PyYAML as the test's
own oracle (the node reads it with drum_description's kit parser)."""

import threading
import unittest
from pathlib import Path

import rospy
import rostest
import yaml
from visualization_msgs.msg import Marker, MarkerArray

from drum_msgs.msg import DrumHit, DrumHits

KIT = Path(__file__).resolve().parents[1] / "config" / "kit.yaml"


def wait_for(predicate, seconds=20.0):
    deadline = rospy.Time.now() + rospy.Duration(seconds)
    while not predicate() and rospy.Time.now() < deadline and not rospy.is_shutdown():
        rospy.sleep(0.05)
    return predicate()


class KitMarkers(unittest.TestCase):
    def test_markers_match_kit_yaml_and_hits_flash(self) -> None:
        kit = yaml.safe_load(KIT.read_text())
        self.assertEqual(yaml.safe_load(rospy.get_param("kit_description")), kit)
        got = {}
        lock = threading.Lock()

        def keep(name):
            def cb(msg):
                with lock:
                    got.setdefault(name, []).append(msg)

            return cb

        rospy.Subscriber("/drum_kit/markers", MarkerArray, keep("kit"))
        rospy.Subscriber("/drum_kit/hit_markers", MarkerArray, keep("hits"))
        self.assertTrue(wait_for(lambda: "kit" in got), "no latched MarkerArray on /drum_kit/markers")
        markers = got["kit"][0].markers
        cylinders = [m for m in markers if m.ns == "drums"]
        labels = [m for m in markers if m.ns == "labels"]
        self.assertEqual(len(cylinders), len(kit["drums"]))
        self.assertEqual([m.text for m in labels], [d["code"] for d in kit["drums"]])
        for i, (m, d) in enumerate(zip(cylinders, kit["drums"])):
            with self.subTest(drum=d["code"]):
                self.assertEqual(m.header.frame_id, kit["frame"])
                self.assertEqual(m.type, Marker.CYLINDER)
                self.assertEqual(m.id, i)
                depth = max(d["shell_depth"], 0.01)
                # Flat drums (no rpy in kit.yaml): the top face of the cylinder is the playing surface.
                self.assertEqual(d.get("rpy", [0, 0, 0]), [0, 0, 0])
                self.assertAlmostEqual(m.pose.position.x, d["position"][0], places=9)
                self.assertAlmostEqual(m.pose.position.y, d["position"][1], places=9)
                self.assertAlmostEqual(m.pose.position.z + m.scale.z / 2, d["position"][2], places=9)
                self.assertAlmostEqual(m.pose.orientation.w, 1.0, places=12)
                self.assertAlmostEqual(m.scale.x, 2 * d["radius"], places=9)
                self.assertAlmostEqual(m.scale.y, 2 * d["radius"], places=9)
                self.assertAlmostEqual(m.scale.z, depth, places=9)
                for got_c, want in zip((m.color.r, m.color.g, m.color.b), d["colour"]):
                    self.assertAlmostEqual(got_c, want, places=6)
                self.assertEqual(m.color.a, 1.0)

        pub = rospy.Publisher("/drum/hits", DrumHits, queue_size=10)
        hh = next(i for i, d in enumerate(kit["drums"]) if d["code"] == "HH")
        hit = DrumHit(drum="HH", stick="left", speed=2.0)
        hit.stamp = rospy.Time(1, 5_000_000)
        msg = DrumHits(window_start=rospy.Time(1), window_end=rospy.Time(1, 10_000_000), hits=[hit])
        self.assertTrue(wait_for(lambda: pub.get_num_connections() > 0), "kit_markers does not subscribe to /drum/hits")

        def flashed():
            pub.publish(msg)
            return "hits" in got

        self.assertTrue(wait_for(flashed), "no flash on /drum_kit/hit_markers after a hit")
        flash = got["hits"][0].markers
        self.assertEqual(len(flash), 1)
        f = flash[0]
        d = kit["drums"][hh]
        self.assertEqual((f.ns, f.id, f.type, f.header.frame_id), ("hits", hh, Marker.CYLINDER, kit["frame"]))
        self.assertEqual(f.header.stamp, hit.stamp)
        self.assertAlmostEqual(f.pose.position.x, d["position"][0], places=9)
        self.assertAlmostEqual(f.pose.position.y, d["position"][1], places=9)
        self.assertLess(abs(f.pose.position.z - d["position"][2]), f.scale.z)
        self.assertGreaterEqual(f.scale.x, 2 * d["radius"])
        self.assertTrue(0 < f.lifetime.to_sec() <= 0.5)
        self.assertTrue(all(c > w for c, w in zip((f.color.r, f.color.g, f.color.b), d["colour"])))
        # Every flash array holds that one hit (the window may have been published several times before the
        # subscriber connected).
        self.assertTrue(all(len(a.markers) == 1 and a.markers[0].id == hh for a in got["hits"]))


if __name__ == "__main__":
    rospy.init_node("kit_markers_check")
    rostest.rosrun("drum_description", "kit_markers_check", KitMarkers)
