// drum_motion/PlannerNodelet: the strike planner as a nodelet, the same PlannerNode as the stand-alone
// drum_planner. Its callbacks run on the nodelet's multi-threaded queue, so that one waiting for the simulator's
// /clock holds no other up. Loaded by name through pluginlib (nodelet_plugins.xml), or made directly by a program
// that composes the nodelets it links (trial_pipeline).
#pragma once

#include "drum_motion/planner_node.h"

#include <drum_description/ros_nodelet.h>

namespace drum_motion
{

class PlannerNodelet : public drum_description::NodeNodelet<PlannerNode>
{
  ros::NodeHandle nodeHandle() override { return getMTNodeHandle(); }
  ros::NodeHandle privateHandle() override { return getMTPrivateNodeHandle(); }
};

}  // namespace drum_motion
