#include "drum_motion/planner_nodelet.h"

#include "drum_motion/planner_node.h"

#include <pluginlib/class_list_macros.hpp>

namespace drum_motion
{

PlannerNodelet::PlannerNodelet() = default;
PlannerNodelet::~PlannerNodelet() = default;

void PlannerNodelet::onInit()
{
  try
  {
    node_ = std::make_unique<PlannerNode>(getMTNodeHandle(), getMTPrivateNodeHandle());
  }
  catch (const std::exception& e)
  {
    NODELET_FATAL("%s", e.what());
    throw;
  }
}

}  // namespace drum_motion

PLUGINLIB_EXPORT_CLASS(drum_motion::PlannerNodelet, nodelet::Nodelet)
