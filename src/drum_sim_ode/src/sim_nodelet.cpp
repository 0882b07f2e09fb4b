#include "drum_sim_ode/sim_nodelet.h"

#include "drum_sim_ode/sim_node.h"

#include <pluginlib/class_list_macros.hpp>

#include <pthread.h>
#include <exception>
#include <future>
#include <memory>

namespace drum_sim_ode
{

SimNodelet::~SimNodelet()
{
  stop_ = true;
  if (thread_.joinable())
    thread_.join();
}

void SimNodelet::onInit()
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

}  // namespace drum_sim_ode

PLUGINLIB_EXPORT_CLASS(drum_sim_ode::SimNodelet, nodelet::Nodelet)
