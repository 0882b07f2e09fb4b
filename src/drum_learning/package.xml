<?xml version="1.0"?>
<package format="3">
  <name>drum_learning</name>
  <version>0.1.0</version>
  <description>Reads drumming trial bags with rosbags (no master) into per-frame multimodal arrays, and trains the
    paper's sensory integration network (convolutional image and audio encoders, joint angles, optional tactile,
    a contractive LSTM autoencoder with modality dropout) with torch; hooks for evaluation and the closed loop.</description>
  <maintainer email="maintainers@users.noreply.drumsim.example">drumsim maintainers</maintainer>
  <license>BSD</license>
  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>drum_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-torch</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <exec_depend>python3-mir-eval</exec_depend>
  <exec_depend>python3-soundfile</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>drum_description</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-catkin-pkg</exec_depend>
  <exec_depend>python3-rospkg</exec_depend>  <!-- rosworker finds packages in its own process -->
  <exec_depend>python3-rosbags-pip</exec_depend>
  <exec_depend>rosbag</exec_depend>
  <exec_depend>rosgraph</exec_depend>
  <exec_depend>rosnode</exec_depend>
  <exec_depend>rosparam</exec_depend>
  <exec_depend>roslaunch</exec_depend>
  <exec_depend>rosbash</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>drum_sim_ode</exec_depend>
  <exec_depend>drum_recording</exec_depend>
  <exec_depend>drum_motion</exec_depend>
  <exec_depend>drum_audio</exec_depend>
  <test_depend>python3-pytest</test_depend>
</package>
