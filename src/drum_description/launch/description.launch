<launch>
  <!-- The robot and the kit as parameters, and tf of the robot from /joint_states. -->
  <arg name="model" default="$(find drum_description)/urdf/drummer.urdf"/>
  <arg name="kit" default="$(find drum_description)/config/kit.yaml"/>
  <arg name="state_publisher" default="true"/>

  <param name="robot_description" textfile="$(arg model)"/>
  <param name="kit_description" textfile="$(arg kit)"/>
  <rosparam command="load" ns="ready_pose" file="$(find drum_description)/config/ready_pose.yaml"/>
  <rosparam command="load" file="$(find drum_description)/config/joint_limits.yaml"/>

  <node if="$(arg state_publisher)" name="robot_state_publisher" pkg="robot_state_publisher"
        type="robot_state_publisher">
    <param name="publish_frequency" value="50.0"/>
  </node>
</launch>
