// drum_planner: the strike planner as a stand-alone node (the nodelet drum_motion/PlannerNodelet is the same
// PlannerNode). ~tab FILE plays that tab once at start-up; a bad or infeasible one exits 1 unpublished.
#include "drum_description/description.h"
#include "drum_motion/planner_node.h"

#include <ros/ros.h>

#include <memory>
#include <string>

int main(int argc, char** argv)
{
  ros::init(argc, argv, "drum_planner");
  std::unique_ptr<drum_motion::PlannerNode> node;
  try
  {
    node = std::make_unique<drum_motion::PlannerNode>(ros::NodeHandle(), ros::NodeHandle("~"));
  }
  catch (const std::exception& e)
  {
    ROS_FATAL("drum_planner: %s", e.what());
    return 1;
  }
  // Two threads: a service call waiting for the simulator does not stall the other callbacks.
  ros::AsyncSpinner spinner(2);
  spinner.start();
  std::string tab;
  if (ros::param::get("~tab", tab) && !tab.empty())
  {
    try
    {
      node->playText(drum_description::readTextFile(tab, "tab"), tab);  // parses and plans before it waits or publishes
    }
    catch (const std::exception& e)
    {
      ROS_FATAL("%s", e.what());
      return 1;
    }
  }
  ros::waitForShutdown();
  return 0;
}
