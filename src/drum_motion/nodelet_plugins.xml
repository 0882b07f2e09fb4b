<library path="lib/libdrum_planner_nodelet">
  <class name="drum_motion/PlannerNodelet" type="drum_motion::PlannerNodelet" base_class_type="nodelet::Nodelet">
    <description>The strike planner (the drum_planner node's PlannerNode): ~play plans a tab and publishes its
      score and joint trajectory at the simulator's paused time.</description>
  </class>
</library>
