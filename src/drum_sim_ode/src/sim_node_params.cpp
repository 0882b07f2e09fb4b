#include "drum_sim_ode/sim_node_params.h"

#include <cmath>

namespace drum_sim_ode
{
namespace
{

int64_t seconds(double s)
{
  return std::llround(s * 1e9);
}
int64_t period(double rate_hz)
{
  return rate_hz > 0.0 ? std::llround(1e9 / rate_hz) : 0;
}

}  // namespace

SimNodeParams readSimNodeParams(const drum_description::Parameters& param)
{
  using drum_description::ParameterError;
  SimNodeParams p;
  SimulationParams& sim = p.simulation;
  sim.step_ns = seconds(param.number("physics_step", 0.001, 1e-5, 0.01));
  sim.world.gravity = param.number("gravity", -9.81, -100.0, 100.0);
  sim.world.solver = param.text("solver", "dantzig");
  if (sim.world.solver != "dantzig" && sim.world.solver != "quick")
    throw ParameterError(param.where("solver") + " must be 'dantzig' or 'quick'");
  sim.world.quick_iterations = param.integer("quick_iterations", 50, 1, 10000);
  sim.world.erp = param.number("erp", 0.2, 0.0, 1.0);
  sim.world.cfm = param.number("cfm", 1e-9, 0.0, 1.0);
  sim.world.contact_friction = param.number("contact_friction", 0.6, 0.0, 100.0);
  sim.world.contact_bounce_velocity = param.number("contact_bounce_velocity", 0.05, 0.0, 10.0);
  sim.world.surface_thickness = param.number("surface_thickness", 0.02, 1e-4, 1.0);
  sim.controller.position_gain = param.number("position_gain", 200.0, 0.0, 1e6);
  sim.controller.gravity_compensation = param.flag("gravity_compensation", true);
  sim.rearm_height = param.number("rearm_height", 0.005, 0.0, 1.0);
  sim.fast_path = param.flag("fast_path", true);

  p.real_time_factor = param.number("real_time_factor", 0.0, 0.0, 1000.0);
  p.runner.clock_period_ns = period(param.number("clock_rate", 50.0, 0.0, 1e6));
  p.paused_clock_rate = param.number("paused_clock_rate", 100.0, 0.1, 1000.0);
  p.runner.joint_state_period_ns = period(param.number("joint_state_rate", 200.0, 0.0, 1e6));
  p.runner.tf_period_ns = period(param.number("tf_rate", 50.0, 0.0, 1e6));
  p.runner.hits_window_ns = seconds(param.number("hits_window", 0.01, 1e-6, 10.0));
  p.runner.tail_ns = seconds(param.number("tail", 0.5, 0.0, 3600.0));
  p.exit_when_done = param.flag("exit_when_done", false);
  p.exit_delay = param.number("exit_delay", 0.5, 0.0, 60.0);
  p.wait_for_subscribers = param.texts("wait_for_subscribers");
  p.wait_for_nodes = param.texts("wait_for_nodes");

  const double camera_rate = param.number("camera/rate", 50.0, 0.0, 1e6);
  p.camera_enabled = camera_rate > 0.0;
  p.runner.camera_period_ns = period(camera_rate);
  const int camera_size = param.integer("camera/size", 64, 1, 4096);
  p.camera.width = param.integer("camera/width", camera_size, 1, 4096);
  p.camera.height = param.integer("camera/height", camera_size, 1, 4096);
  p.camera.horizontal_fov = param.number("camera/horizontal_fov", 1.3, 0.01, 3.0);
  p.camera.optical_frame = param.text("camera/frame", "head_camera_optical");
  p.camera.floor_height = param.number("camera/floor_height", -0.93, -100.0, 100.0);
  try
  {
    validateRunnerParams(p.runner, sim.step_ns);
  }
  catch (const ModelError& e)  // "name: problem", the name relative to the node's private namespace
  {
    const std::string what = e.what();
    const auto colon = what.find(':');
    if (colon == std::string::npos)
      throw ParameterError(what);
    throw ParameterError(param.where(what.substr(0, colon)) + what.substr(colon));
  }
  return p;
}

}  // namespace drum_sim_ode
