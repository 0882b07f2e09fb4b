#include "drum_motion/planner_nodelet.h"

#include <pluginlib/class_list_macros.hpp>

PLUGINLIB_EXPORT_CLASS(drum_motion::PlannerNodelet, nodelet::Nodelet)
