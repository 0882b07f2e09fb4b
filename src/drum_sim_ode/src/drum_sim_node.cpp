// drum_sim: the simulator as a stand-alone node (the nodelet drum_sim_ode/SimNodelet is the same SimNode).
#include "drum_description/batch_scheduling.h"
#include "drum_sim_ode/sim_node.h"

#include <ros/ros.h>

#include <cstdio>
#include <memory>

int main(int argc, char** argv)
{
  setvbuf(stdout, nullptr, _IOLBF, 0);               // log lines reach a pipe (roslaunch, a script) as they happen
  drum_description::scheduleAsBatchJob("drum_sim");  // bench/sim: the node about 1.6 times as fast
  ros::init(argc, argv, "drum_sim");
  std::unique_ptr<drum_sim_ode::SimNode> node;
  try
  {
    node = std::make_unique<drum_sim_ode::SimNode>(ros::NodeHandle(), ros::NodeHandle("~"));
  }
  catch (const std::exception& e)
  {
    ROS_FATAL("drum_sim: %s", e.what());  // rosconsole writes FATAL to stderr
    return 2;
  }
  const std::atomic<bool> never(false);
  node->run(never);
  return 0;
}
