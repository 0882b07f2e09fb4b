// drum_motion/PlannerNodelet: the strike planner as a nodelet, the same PlannerNode as the stand-alone
// drum_planner. Its ~play service runs on the nodelet's multi-threaded queue, so that a call waiting for the
// simulator's /clock holds no other callback up. Loaded by name through pluginlib (nodelet_plugins.xml), or made
// directly by a program that composes the nodelets it links (trial_pipeline).
#pragma once

#include <nodelet/nodelet.h>

#include <memory>

namespace drum_motion
{

class PlannerNode;

class PlannerNodelet : public nodelet::Nodelet
{
public:
  PlannerNodelet();  // out of line, as the destructor: the node's class is complete only there
  ~PlannerNodelet() override;
  // The node, once loaded: for a program that holds the nodelet and calls it directly (trial_pipeline).
  PlannerNode& node() { return *node_; }

private:
  void onInit() override;

  std::unique_ptr<PlannerNode> node_;
};

}  // namespace drum_motion
