<?xml version="1.0"?>
<package format="3">
  <name>drum_audio</name>
  <version>0.1.0</version>
  <description>Sample-accurate drum synthesis from contacts: a ROS-free synthesis library (modal membranes,
    metal partial clusters, WAV samples, a seeded noise floor), the drum_synth node (/drum/hits to
    /drum/audio; its glue class is also the nodelet drum_audio/SynthNodelet), and the synth_score and bag_to_wav tools.</description>
  <maintainer email="maintainers@users.noreply.drumsim.example">drumsim maintainers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>roscpp</build_depend>
  <exec_depend>roscpp</exec_depend>
  <depend>roslib</depend>
  <depend>rosbag</depend>
  <build_depend>sensor_msgs</build_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <depend>drum_msgs</depend>
  <depend>drum_description</depend>
  <depend>drum_tabs</depend>
  <depend>libsndfile1-dev</depend>
  <depend>yaml-cpp</depend>
  <depend>libopencv-dev</depend>
  <exec_depend>ffmpeg</exec_depend>
  <test_depend>gtest</test_depend>
  <test_depend>rostest</test_depend>
  <test_depend>rospy</test_depend>
  <test_depend>python3-numpy</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-soundfile</test_depend>
  <test_depend>python3-yaml</test_depend>
  <test_depend>tf2_ros</test_depend>
  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
