// What the drum_sim node reads from its private parameters (config/sim.yaml documents each), read and
// checked without ROS from a drum_description::Parameters, so that a plain map can stand for the parameter
// server in a test.
#pragma once

#include "drum_description/parameters.h"
#include "drum_sim_ode/head_camera_renderer.h"
#include "drum_sim_ode/simulation.h"
#include "drum_sim_ode/trial_runner.h"

#include <string>
#include <vector>

namespace drum_sim_ode
{

struct SimNodeParams
{
  SimulationParams simulation;
  RunnerParams runner;
  CameraParams camera;
  bool camera_enabled = true;        // camera/rate > 0
  double real_time_factor = 0.0;     // 0: as fast as it goes
  double paused_clock_rate = 100.0;  // Hz of /clock while no trial runs
  bool exit_when_done = false;
  double exit_delay = 0.5;                        // s between the end of the trial and the exit
  std::vector<std::string> wait_for_subscribers;  // topics, as given
  std::vector<std::string> wait_for_nodes;        // node names, as given (the node resolves them)
};

// The node's parameters from `private_params` (read in the node's private namespace); the defaults where one
// is not set. Throws drum_description::ParameterError naming the first bad one.
SimNodeParams readSimNodeParams(const drum_description::Parameters& private_params);

}  // namespace drum_sim_ode
