<?xml version="1.0"?>
<package format="3">
  <name>drum_audio</name>
  <version>0.1.0</version>
  <description>Sample-accurate drum synthesis from contacts. (The synthesiser lands with its own issue.)</description>
  <maintainer email="maintainers@users.noreply.drumsim.example">drumsim maintainers</maintainer>
  <license>BSD</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>drum_msgs</depend>
  <depend>drum_description</depend>
</package>
