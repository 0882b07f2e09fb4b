<launch>
  <!-- One trial to a rosbag, for roslaunch users; the same wiring as scripts/record.sh:
         roslaunch drum_sim_ode record.launch tab:=$(pwd)/tabs/rock_basic.tab bag:=/tmp/rock.bag
       drum_sim, drum_synth, drum_planner and `rosbag record` of every topic of docs/contract.md on sim time; the simulator
       holds time until the recorder and the synth are connected (the synth subscribes once the recorder is connected to
       its audio), plays the tab's trajectory and exits, which
       ends the launch. Unlike record.sh this neither checks the bag nor writes it under a temporary name
       first: check it with scripts/check_bag.sh BAG. Give absolute paths (roslaunch runs nodes in ~/.ros). -->
  <arg name="tab"/>
  <arg name="bag"/>
  <arg name="seed" default="0"/>
  <arg name="real_time_factor" default="4.0" doc="rosbag record's queue of 100 messages per topic overflows unpaced"/>

  <include file="$(find drum_sim_ode)/launch/sim.launch">
    <arg name="exit_when_done" value="true"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <arg name="wait_for_subscribers" value="[/drum/hits, /joint_states, /head_camera/image_raw, /drum_sim/trial_done]"/>
    <arg name="wait_for_nodes" value="[/recorder, /drum_synth]"/>
  </include>
  <include file="$(find drum_audio)/launch/synth.launch">
    <arg name="seed" value="$(arg seed)"/>
    <arg name="wait_for_nodes" value="[/recorder]"/>
  </include>
  <include file="$(find drum_motion)/launch/planner.launch">
    <arg name="tab" value="$(arg tab)"/>
  </include>
  <node name="recorder" pkg="rosbag" type="record" output="screen"
        args="-O $(arg bag) /clock /joint_states /head_camera/image_raw /head_camera/camera_info /tf /tf_static
              /drum_sim/joint_trajectory /drum/score /drum/hits /drum/audio /drum_sim/trial_done"/>
</launch>
