<library path="lib/libdrum_sim_nodelet">
  <class name="drum_sim_ode/SimNodelet" type="drum_sim_ode::SimNodelet" base_class_type="nodelet::Nodelet">
    <description>The ODE simulator (the drum_sim node's SimNode) on a thread of its own: joint states, /tf, drum
      hits, head-camera images and /clock, trial after trial.</description>
  </class>
</library>
