<?xml version="1.0"?>
<package format="3">
  <name>drum_motion</name>
  <version>0.1.0</version>
  <description>Drum tabs, MIDI import and the KDL strike planner that turns a tab into joint trajectories.
    (The parser and planner land with their own issue.)</description>
  <maintainer email="maintainers@users.noreply.drumsim.example">drumsim maintainers</maintainer>
  <license>BSD</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>drum_msgs</depend>
  <depend>drum_description</depend>
</package>
