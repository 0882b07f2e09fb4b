<?xml version="1.0"?>
<package format="3">
  <name>drum_sim_ode</name>
  <version>0.1.0</version>
  <description>The ODE simulator that replaces Gazebo: physics of the drummer and kit, drum contacts,
    OSMesa head camera and the simulation clock. (The node lands with its own issue.)</description>
  <maintainer email="maintainers@users.noreply.drumsim.example">drumsim maintainers</maintainer>
  <license>BSD</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>drum_msgs</depend>
  <depend>drum_description</depend>
</package>
