<?xml version="1.0"?>
<package format="3">
  <name>drum_description</name>
  <version>0.1.0</version>
  <description>The drummer robot (Baxter kinematics, two drumsticks), its head camera and the six-piece drum kit;
    a ROS-free library that parses the kit and solves stick-tip kinematics with KDL.</description>
  <maintainer email="maintainers@users.noreply.drumsim.example">drumsim maintainers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>kdl_parser</depend>
  <depend>orocos_kdl</depend>
  <depend>urdfdom</depend>
  <depend>yaml-cpp</depend>
  <build_depend>roscpp</build_depend>
  <exec_depend>roscpp</exec_depend>
  <build_depend>visualization_msgs</build_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <build_depend>drum_msgs</build_depend>
  <exec_depend>drum_msgs</exec_depend>
  <exec_depend>robot_state_publisher</exec_depend>
  <exec_depend>liburdfdom-tools</exec_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>rosbag</exec_depend>
  <exec_depend>roslaunch</exec_depend>
  <test_depend>gtest</test_depend>
  <test_depend>rospy</test_depend>
  <test_depend>sensor_msgs</test_depend>
  <test_depend>tf2_ros</test_depend>
  <test_depend>python3-yaml</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>rostest</test_depend>
  <test_depend>xvfb</test_depend>
  <test_depend>ffmpeg</test_depend>
  <test_depend>python3-numpy</test_depend>
</package>
