#!/usr/bin/env python3
"""rostest: robot_description and kit_description are loaded and tf reaches every stick tip and the camera."""

import unittest

import rospy
import rostest
import tf2_ros
import yaml
from sensor_msgs.msg import JointState

ARM = ["s0", "s1", "e0", "e1", "w0", "w1", "w2"]
JOINTS = [f"{side}_{j}" for side in ("left", "right") for j in ARM] + ["head_pan"]


class DescriptionLaunch(unittest.TestCase):
    def test_parameters_and_tf(self) -> None:
        self.assertIn('<robot name="drummer">', rospy.get_param("robot_description"))
        kit = yaml.safe_load(rospy.get_param("kit_description"))
        self.assertEqual([d["code"] for d in kit["drums"]], ["SD", "HH", "CC", "RC", "T1", "T2"])

        buffer = tf2_ros.Buffer()
        tf2_ros.TransformListener(buffer)
        pub = rospy.Publisher("/joint_states", JointState, queue_size=1)
        deadline = rospy.Time.now() + rospy.Duration(20.0)
        found = set()
        targets = ["left_stick_tip", "right_stick_tip", "head_camera_optical"]
        while rospy.Time.now() < deadline and len(found) < len(targets):
            msg = JointState(name=JOINTS, position=[0.0] * len(JOINTS))
            msg.header.stamp = rospy.Time.now()
            pub.publish(msg)
            for frame in targets:
                if buffer.can_transform("base", frame, rospy.Time(0)):
                    found.add(frame)
            rospy.sleep(0.05)
        self.assertEqual(found, set(targets))
        # With every joint at zero Baxter's arms stretch forward and out: the left tip is on the left.
        left = buffer.lookup_transform("base", "left_stick_tip", rospy.Time(0)).transform.translation
        right = buffer.lookup_transform("base", "right_stick_tip", rospy.Time(0)).transform.translation
        self.assertGreater(left.y, 0.3)
        self.assertLess(right.y, -0.3)
        self.assertAlmostEqual(left.x, right.x, places=6)


if __name__ == "__main__":
    rospy.init_node("description_launch_check")
    rostest.rosrun("drum_description", "description_launch", DescriptionLaunch)
