<launch>
  <!-- The strike planner. Needs robot_description, kit_description, ready_pose and joint_limits on the
       parameter server (drum_description/launch/description.launch; load_description:=true loads them
       here, without robot_state_publisher). tab:=FILE plays FILE once at start-up; with or without it the
       node serves /drum_planner/play (drum_msgs/PlayTab). -->
  <arg name="tab" default=""/>
  <arg name="load_description" default="false"/>
  <arg name="params" default="$(find drum_motion)/config/planner.yaml"/>

  <include if="$(arg load_description)" file="$(find drum_description)/launch/description.launch">
    <arg name="state_publisher" value="false"/>
  </include>

  <node name="drum_planner" pkg="drum_motion" type="drum_planner" output="screen">
    <rosparam command="load" file="$(arg params)"/>
    <param name="tab" value="$(arg tab)"/>
  </node>
</launch>
