<launch>
  <!-- The simulator with the robot and kit descriptions; it owns /clock, so every node here uses sim time.
       No robot_state_publisher: drum_sim publishes /tf and /tf_static itself. -->
  <arg name="config" default="$(find drum_sim_ode)/config/sim.yaml"/>
  <arg name="exit_when_done" default="false"/>
  <arg name="real_time_factor" default="0.0"/>
  <arg name="wait_for_subscribers" default="[]"/>  <!-- e.g. "[/joint_states, /drum/hits]" -->
  <arg name="wait_for_nodes" default="[]"/>        <!-- e.g. "[/drum_synth]" -->
  <arg name="launch_prefix" default=""/>           <!-- e.g. "taskset -c 0" to pin the simulator to one core -->
  <param name="/use_sim_time" value="true"/>
  <include file="$(find drum_description)/launch/description.launch">
    <arg name="state_publisher" value="false"/>
  </include>
  <node name="drum_sim" pkg="drum_sim_ode" type="drum_sim" output="screen" required="$(arg exit_when_done)"
        launch-prefix="$(arg launch_prefix)">
    <rosparam command="load" file="$(arg config)"/>
    <param name="exit_when_done" value="$(arg exit_when_done)"/>
    <param name="real_time_factor" value="$(arg real_time_factor)"/>
    <rosparam param="wait_for_subscribers" subst_value="true">$(arg wait_for_subscribers)</rosparam>
    <rosparam param="wait_for_nodes" subst_value="true">$(arg wait_for_nodes)</rosparam>
  </node>
</launch>
