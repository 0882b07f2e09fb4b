<?xml version="1.0"?>
<package format="3">
  <name>drum_motion</name>
  <version>0.1.0</version>
  <description>Drum tabs, MIDI import and the KDL strike planner that turns a tab into joint trajectories:
    the ROS-free library (tab parser, motion primitives, StrikePlanner, forward-kinematics checks), the
    drum_tab and make_primitives tools, midi_to_tab and random_tab, and the drum_planner node
    (its glue class is also the nodelet drum_motion/PlannerNodelet).</description>
  <maintainer email="maintainers@users.noreply.drumsim.example">drumsim maintainers</maintainer>
  <license>BSD</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>drum_msgs</depend>
  <depend>drum_description</depend>
  <depend>drum_tabs</depend>
  <depend>roscpp</depend>
  <depend>roslib</depend>
  <depend>std_msgs</depend>
  <depend>trajectory_msgs</depend>
  <depend>rosgraph_msgs</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <build_depend>eigen</build_depend>
  <build_depend>yaml-cpp</build_depend>
  <exec_depend>python3-mido</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-rospkg</exec_depend>  <!-- tab_files finds drum_description -->
  <test_depend>gtest</test_depend>
  <test_depend>rospy</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>rostest</test_depend>
  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
