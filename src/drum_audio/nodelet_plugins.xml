<library path="lib/libdrum_synth_nodelet">
  <class name="drum_audio/SynthNodelet" type="drum_audio::SynthNodelet" base_class_type="nodelet::Nodelet">
    <description>The drum synth (the drum_synth node's SynthNode): /drum/hits windows to /drum/audio chunks.</description>
  </class>
</library>
