<?xml version="1.0"?>
<package format="3">
  <name>drum_learning</name>
  <version>0.1.0</version>
  <description>Reads drumming bags with rosbags and trains and evaluates the multimodal integration network
    (torch). (The dataset, model and jobs land with their own issues.)</description>
  <maintainer email="maintainers@users.noreply.drumsim.example">drumsim maintainers</maintainer>
  <license>BSD</license>
  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>drum_msgs</exec_depend>
</package>
