// drum_motion/PlannerNodelet: the strike planner as a nodelet, the same PlannerNode as the stand-alone
// drum_planner. Its ~play service runs on the nodelet's multi-threaded queue, so that a call waiting for the
// simulator's /clock holds no other callback up.
#include "drum_motion/planner_node.h"

#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <memory>

namespace drum_motion
{

class PlannerNodelet : public nodelet::Nodelet
{
  void onInit() override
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

  std::unique_ptr<PlannerNode> node_;
};

}  // namespace drum_motion

PLUGINLIB_EXPORT_CLASS(drum_motion::PlannerNodelet, nodelet::Nodelet)
