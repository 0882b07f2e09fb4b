<?xml version="1.0"?>
<package format="3">
  <name>drum_tabs</name>
  <version>0.1.0</version>
  <description>Drum tabs: the tab format (a ROS-free parser into timed beats, with the loudness marks and the
    impact speed each asks of a stroke, shared by the planner and the synth) and the workspace's tabs (tabs/,
    which the other packages find by this package's name).</description>
  <maintainer email="maintainers@users.noreply.drumsim.example">drumsim maintainers</maintainer>
  <license>BSD</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>drum_description</depend>
  <test_depend>gtest</test_depend>
</package>
