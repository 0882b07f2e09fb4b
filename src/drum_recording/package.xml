<?xml version="1.0"?>
<package format="3">
  <name>drum_recording</name>
  <version>0.1.0</version>
  <description>Recording of trials: TrialBag (one trial's bag from a long-lived recorder: any topic as it comes,
    latched topics re-written at the start of every bag, the coverage of the sim-time streams tracked; no master;
    written by BagWriter, rosbag's bytes a chunk at a time)
    and trial_recorder, the node whose start and stop services the dataset workers call (its glue class is also
    the nodelet drum_recording/TrialRecorderNodelet); trial_pipeline runs the recorder, the synth, the simulator
    and the planner as nodelets of one process.</description>
  <maintainer email="maintainers@users.noreply.drumsim.example">drumsim maintainers</maintainer>
  <license>BSD</license>
  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>roscpp</build_depend>
  <exec_depend>roscpp</exec_depend>
  <depend>rosbag</depend>
  <depend>topic_tools</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <depend>xmlrpcpp</depend>  <!-- trial_pipeline's own master -->
  <depend>drum_audio</depend>  <!-- trial_pipeline links their nodelets -->
  <depend>drum_sim_ode</depend>
  <depend>drum_motion</depend>
  <build_depend>drum_description</build_depend>  <!-- headers: batch_scheduling.h, ros_batched_queue.h -->
  <build_depend>drum_msgs</build_depend>
  <exec_depend>drum_msgs</exec_depend>
  <build_depend>rosgraph_msgs</build_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <build_depend>sensor_msgs</build_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <build_depend>tf2_msgs</build_depend>
  <exec_depend>tf2_msgs</exec_depend>
  <test_depend>gtest</test_depend>
  <test_depend>std_msgs</test_depend>
  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
