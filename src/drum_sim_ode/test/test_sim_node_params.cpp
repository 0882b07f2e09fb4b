// The drum_sim node's parameters from a plain map: the defaults of config/sim.yaml's absent entries, each
// value where it lands, and the parameter named in each refusal.
#include "drum_sim_ode/sim_node_params.h"

#include <gtest/gtest.h>

#include <string>

using drum_description::ParameterError;
using drum_description::Parameters;
using drum_description::ParameterValue;
using drum_sim_ode::readSimNodeParams;
using drum_sim_ode::SimNodeParams;

namespace
{

SimNodeParams read(std::map<std::string, ParameterValue> values)
{
  return readSimNodeParams(Parameters(std::move(values), "/drum_sim"));
}

std::string errorOf(std::map<std::string, ParameterValue> values)
{
  try
  {
    read(std::move(values));
  }
  catch (const ParameterError& e)
  {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(SimNodeParams, DefaultsWithoutParameters)
{
  const SimNodeParams p = read({});
  EXPECT_EQ(p.simulation.step_ns, 1000000);
  EXPECT_EQ(p.simulation.world.solver, "dantzig");
  EXPECT_EQ(p.simulation.world.gravity, -9.81);
  EXPECT_TRUE(p.simulation.controller.gravity_compensation);
  EXPECT_EQ(p.runner.clock_period_ns, 20000000);
  EXPECT_EQ(p.runner.joint_state_period_ns, 5000000);
  EXPECT_EQ(p.runner.tf_period_ns, 20000000);
  EXPECT_EQ(p.runner.camera_period_ns, 20000000);
  EXPECT_EQ(p.runner.hits_window_ns, 10000000);
  EXPECT_EQ(p.runner.tail_ns, 500000000);
  EXPECT_TRUE(p.camera_enabled);
  EXPECT_EQ(p.camera.width, 64);
  EXPECT_EQ(p.camera.height, 64);
  EXPECT_EQ(p.camera.optical_frame, "head_camera_optical");
  EXPECT_EQ(p.real_time_factor, 0.0);
  EXPECT_EQ(p.paused_clock_rate, 100.0);
  EXPECT_FALSE(p.exit_when_done);
  EXPECT_EQ(p.exit_delay, 0.5);
  EXPECT_TRUE(p.wait_for_subscribers.empty());
  EXPECT_TRUE(p.wait_for_nodes.empty());
}

TEST(SimNodeParams, EachValueWhereItLands)
{
  const SimNodeParams p = read({ { "physics_step", 0.002 },
                                 { "solver", std::string("quick") },
                                 { "quick_iterations", 20 },
                                 { "fast_path", false },
                                 { "clock_rate", 0 },
                                 { "joint_state_rate", 100 },
                                 { "tail", 1 },
                                 { "exit_when_done", true },
                                 { "wait_for_subscribers", std::vector<std::string>{ "/drum/hits" } },
                                 { "wait_for_nodes", std::vector<std::string>{ "synth" } },
                                 { "camera/rate", 0.0 },
                                 { "camera/size", 32 },
                                 { "camera/height", 16 } });
  EXPECT_EQ(p.simulation.step_ns, 2000000);
  EXPECT_EQ(p.simulation.world.solver, "quick");
  EXPECT_EQ(p.simulation.world.quick_iterations, 20);
  EXPECT_FALSE(p.simulation.fast_path);
  EXPECT_EQ(p.runner.clock_period_ns, 0);  // 0 Hz: only at the start and end of a trial
  EXPECT_EQ(p.runner.joint_state_period_ns, 10000000);
  EXPECT_EQ(p.runner.tail_ns, 1000000000);
  EXPECT_TRUE(p.exit_when_done);
  EXPECT_EQ(p.wait_for_subscribers, std::vector<std::string>{ "/drum/hits" });
  EXPECT_EQ(p.wait_for_nodes, std::vector<std::string>{ "synth" });
  EXPECT_FALSE(p.camera_enabled);
  EXPECT_EQ(p.runner.camera_period_ns, 0);
  EXPECT_EQ(p.camera.width, 32);
  EXPECT_EQ(p.camera.height, 16);
}

TEST(SimNodeParams, NamesTheBadParameter)
{
  EXPECT_EQ(errorOf({ { "physics_step", 0.5 } }),
            "parameter /drum_sim/physics_step = 0.500000 must lie in [0.000010, 0.010000]");
  EXPECT_EQ(errorOf({ { "solver", std::string("pgs") } }), "parameter /drum_sim/solver must be 'dantzig' or 'quick'");
  EXPECT_EQ(errorOf({ { "quick_iterations", 2.5 } }), "parameter /drum_sim/quick_iterations must be an integer");
  EXPECT_EQ(errorOf({ { "fast_path", 1 } }), "parameter /drum_sim/fast_path must be true or false");
  EXPECT_EQ(errorOf({ { "camera/frame", 3 } }), "parameter /drum_sim/camera/frame must be a string");
  EXPECT_EQ(errorOf({ { "wait_for_nodes", std::string("synth") } }),
            "parameter /drum_sim/wait_for_nodes must be a list of strings");
  // A period that is no whole number of physics steps: validateRunnerParams names it, in this namespace.
  EXPECT_EQ(errorOf({ { "joint_state_rate", 300 } }).find("parameter /drum_sim/joint_state_rate: "), 0u);
}
