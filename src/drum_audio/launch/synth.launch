<launch>
  <!-- drum_synth: /drum/hits -> /drum/audio. It needs kit_description, which description.launch loads
       (with_description:=true includes it here). -->
  <arg name="config" default="$(find drum_audio)/config/synth.yaml"/>
  <arg name="seed" default="" doc="overrides the config's seed"/>
  <arg name="noise_level" default="" doc="overrides the config's noise_level (0 turns the noise floor off)"/>
  <arg name="wait_for_nodes" default="[]" doc="nodes (e.g. [/recorder]) that must be connected to /drum/audio before
       the synth subscribes to /drum/hits (and the simulator, waiting for the synth, lets time run)"/>
  <arg name="with_description" default="false"/>
  <arg name="required" default="true"/>

  <include if="$(arg with_description)" file="$(find drum_description)/launch/description.launch">
    <arg name="state_publisher" value="false"/>
  </include>

  <node name="drum_synth" pkg="drum_audio" type="drum_synth" output="screen" required="$(arg required)">
    <rosparam command="load" file="$(arg config)"/>
    <param name="sample_dir" value="$(find drum_description)/config"/>
    <param if="$(eval arg('seed') != '')" name="seed" value="$(arg seed)" type="int"/>
    <param if="$(eval arg('noise_level') != '')" name="noise_level" value="$(arg noise_level)" type="double"/>
    <rosparam param="wait_for_nodes" subst_value="true">$(arg wait_for_nodes)</rosparam>
  </node>
</launch>
