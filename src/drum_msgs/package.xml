<?xml version="1.0"?>
<package format="3">
  <name>drum_msgs</name>
  <version>0.1.0</version>
  <description>Messages of the drumming pipeline: Beat, Score, DrumHit, DrumHits, AudioChunk.</description>
  <maintainer email="maintainers@users.noreply.drumsim.example">drumsim maintainers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <exec_depend>message_runtime</exec_depend>
  <test_depend>rosbag</test_depend>
  <test_depend>gtest</test_depend>
  <test_depend>rospy</test_depend>
  <test_depend>python3-numpy</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-rosbags-pip</test_depend>
</package>
