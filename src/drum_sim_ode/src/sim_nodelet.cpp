// drum_sim_ode/SimNodelet: the simulator as a nodelet. The same SimNode as the stand-alone drum_sim, built and
// stepped on a thread of its own (the stepping loop never returns to the manager's callback threads); the
// manager's other nodelets take its messages as shared pointers.
#include "drum_sim_ode/sim_node.h"

#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <pthread.h>
#include <atomic>
#include <exception>
#include <future>
#include <memory>
#include <thread>

namespace drum_sim_ode
{

class SimNodelet : public nodelet::Nodelet
{
public:
  ~SimNodelet() override
  {
    stop_ = true;
    if (thread_.joinable())
      thread_.join();
  }

private:
  // Throws (and the manager refuses to load it) when the parameters or the description are wrong.
  void onInit() override
  {
    std::promise<void> built;
    std::future<void> ready = built.get_future();
    thread_ = std::thread([this, &built] {
      std::unique_ptr<SimNode> node;
      try
      {
        node = std::make_unique<SimNode>(getNodeHandle(), getPrivateNodeHandle());
      }
      catch (...)
      {
        built.set_exception(std::current_exception());
        return;
      }
      built.set_value();
      node->run(stop_);
    });
    pthread_setname_np(thread_.native_handle(), "drum_sim");  // what a per-thread cost table calls it
    try
    {
      ready.get();
    }
    catch (const std::exception& e)
    {
      thread_.join();
      NODELET_FATAL("%s", e.what());
      throw;
    }
  }

  std::atomic<bool> stop_{ false };
  std::thread thread_;
};

}  // namespace drum_sim_ode

PLUGINLIB_EXPORT_CLASS(drum_sim_ode::SimNodelet, nodelet::Nodelet)
