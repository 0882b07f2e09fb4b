// SimNode: the ROS glue of the simulator, the one class behind both the stand-alone node (drum_sim) and the
// nodelet (drum_sim_ode/SimNodelet). It reads the description and its parameters, publishes what the trial
// runner hands out (each message a fresh shared pointer, so a nodelet in the same process takes it without a
// copy) and steps trial after trial in run(), which it leaves to its caller's thread.
#pragma once

#include <ros/node_handle.h>

#include <atomic>
#include <memory>

namespace drum_sim_ode
{

class SimNode
{
public:
  // `node` resolves the global names (robot_description, the topics), `private_node` the node's own parameters
  // (config/sim.yaml). Throws what is wrong with the parameters or the description.
  SimNode(const ros::NodeHandle& node, const ros::NodeHandle& private_node);
  ~SimNode();

  // Steps trial after trial until `stop` is set or ROS shuts down; with exit_when_done, returns after the first.
  // The simulator and its OpenGL context belong to the thread that constructed this object: call it there.
  void run(const std::atomic<bool>& stop);

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace drum_sim_ode
