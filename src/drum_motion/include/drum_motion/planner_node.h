// PlannerNode: the ROS glue of the strike planner, the one class behind both the stand-alone node (drum_planner)
// and the nodelet (drum_motion/PlannerNodelet). It serves ~play (drum_msgs/PlayTab): parse and plan a tab, then
// publish its latched /drum/score and /drum_sim/joint_trajectory at the simulator's paused time; and ~prepare: plan
// a tab ahead of its ~play. It keeps its last plans by tab text.
#pragma once

#include <ros/node_handle.h>
#include <ros/time.h>

#include <memory>
#include <string>
#include <utility>

namespace drum_motion
{

class PlannerNode
{
public:
  // `node` resolves the description and the topics, `private_node` the planner's parameters
  // (config/planner.yaml). Throws what is wrong with them.
  PlannerNode(const ros::NodeHandle& node, const ros::NodeHandle& private_node);
  ~PlannerNode();

  // Parses and plans `text` (named `source` in errors), or takes its kept plan, then publishes it at `start`, the
  // simulator's paused time where the caller knows it, else at the sim time now (waiting for the next /clock);
  // returns that start and the plan's duration. Throws what the parser or the planner says, before anything is
  // published. What ~play does; a program that holds the node (trial_pipeline) calls it directly.
  std::pair<ros::Time, double> playText(const std::string& text, const std::string& source,
                                        const ros::Time& start = ros::Time());
  // Plans `text` ahead of its playText and keeps the plan (a refusal too, which its playText then throws); returns the
  // plan's duration or throws the refusal. What ~prepare does.
  double prepareText(const std::string& text, const std::string& source);

private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace drum_motion
