<?xml version="1.0"?>
<package format="3">
  <name>drum_sim_ode</name>
  <version>0.1.0</version>
  <description>The ODE simulator that replaces Gazebo: physics of the drummer and kit, stiff joint position
    control, stick-on-drum contact onsets, an OSMesa head camera and the simulation clock. A ROS-free library
    (Simulation, RobotWorld, JointTrajectorySpline, ContactDetector, HeadCameraRenderer, TrialRunner) and a
    thin node, drum_sim, whose glue class is also the nodelet drum_sim_ode/SimNodelet.</description>
  <maintainer email="maintainers@users.noreply.drumsim.example">drumsim maintainers</maintainer>
  <license>BSD</license>
  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>roscpp</build_depend>
  <exec_depend>roscpp</exec_depend>
  <build_depend>rosgraph_msgs</build_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <build_depend>std_msgs</build_depend>
  <exec_depend>std_msgs</exec_depend>
  <build_depend>geometry_msgs</build_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <build_depend>sensor_msgs</build_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <build_depend>trajectory_msgs</build_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <depend>tf2_msgs</depend>
  <depend>rosbag</depend>  <!-- record.launch runs rosbag record; sim_bench replays a recorded node -->
  <build_depend>topic_tools</build_depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <depend>drum_msgs</depend>
  <depend>drum_description</depend>
  <depend>orocos_kdl</depend>
  <depend>urdfdom</depend>
  <depend>libode-dev</depend>
  <depend>libosmesa6-dev</depend>
  <depend>libopencv-dev</depend>  <!-- save_head_camera writes PNGs -->
  <exec_depend>drum_audio</exec_depend>  <!-- record.launch starts the synth and the planner -->
  <exec_depend>drum_motion</exec_depend>
  <test_depend>gtest</test_depend>
  <test_depend>rostest</test_depend>
  <test_depend>rospy</test_depend>
  <test_depend>roslib</test_depend>
  <test_depend>rostopic</test_depend>  <!-- bench/sim waits for the node with rostopic -->
  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
