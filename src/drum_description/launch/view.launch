<launch>
  <!-- rviz on the drummer and its kit: the RobotModel, tf, the kit as markers (with a flash per hit) and the head
       camera's image, in the saved config rviz/drummer.rviz.
         roslaunch drum_description view.launch bag:=$(pwd)/results/demo/rock_basic.bag    a recording, replayed
         roslaunch drum_description view.launch    on the master of a live record.launch / sim.launch
       With bag:=FILE, rosbag play (publishing /clock) replays the trial's tf, joint states, camera, hits and score (looped
       unless loop:=false, at rate:=R); without it, a running simulator on the same master provides them. Give an
       absolute path (roslaunch runs nodes in ~/.ros). -->
  <arg name="bag" default="" doc="a recorded trial to replay; empty: view a live simulation on this master"/>
  <arg name="loop" default="true" doc="replay the bag again and again"/>
  <arg name="rate" default="1.0" doc="replay speed (1 = real time)"/>
  <arg name="rviz" default="true" doc="false: only the kit markers and the replay (no window)"/>
  <arg name="config" default="$(find drum_description)/rviz/drummer.rviz"/>

  <!-- Sim time: the replay's /clock (or the simulator's) -->
  <param name="use_sim_time" value="true"/>
  <!-- robot_description (for the RobotModel) and kit_description (for kit_markers); tf comes from the bag or the
       simulator, so no robot_state_publisher -->
  <include file="$(find drum_description)/launch/description.launch">
    <arg name="state_publisher" value="false"/>
  </include>
  <node name="kit_markers" pkg="drum_description" type="kit_markers"/>

  <arg name="topics" value="/tf /tf_static /joint_states /head_camera/image_raw /head_camera/camera_info /drum/hits /drum/score"/>
  <group if="$(eval bag != '')">
    <node if="$(arg loop)" name="player" pkg="rosbag" type="play" required="true"
          args="--clock --quiet --loop --rate $(arg rate) --topics $(arg topics) --bags $(arg bag)"/>
    <node unless="$(arg loop)" name="player" pkg="rosbag" type="play"
          args="--clock --quiet --rate $(arg rate) --topics $(arg topics) --bags $(arg bag)"/>
  </group>
  <node if="$(arg rviz)" name="rviz" pkg="rviz" type="rviz" args="-d $(arg config)" required="true"/>
</launch>
