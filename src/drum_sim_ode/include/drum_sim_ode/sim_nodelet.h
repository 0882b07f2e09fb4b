// drum_sim_ode/SimNodelet: the simulator as a nodelet. The same SimNode as the stand-alone drum_sim, built and
// stepped on a thread of its own (the stepping loop never returns to the manager's callback threads); the
// manager's other nodelets take its messages as shared pointers. Loaded by name through pluginlib
// (nodelet_plugins.xml), or made directly by a program that composes the nodelets it links (trial_pipeline).
#pragma once

#include <nodelet/nodelet.h>

#include <atomic>
#include <thread>

namespace drum_sim_ode
{

class SimNodelet : public nodelet::Nodelet
{
public:
  ~SimNodelet() override;

private:
  // Throws (and the manager refuses to load it) when the parameters or the description are wrong.
  void onInit() override;

  std::atomic<bool> stop_{ false };
  std::thread thread_;
};

}  // namespace drum_sim_ode
