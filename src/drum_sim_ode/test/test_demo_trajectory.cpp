// The demo strokes of tests and bench/sim, planned from the robot's real ready pose (config/ready_pose.yaml of
// drum_description, which the other tests' fixture pose predates) and played in the simulation.
#include "drum_sim_ode/demo_trajectory.h"
#include "drum_sim_ode/simulation.h"

#include "fixtures.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace drum_sim_ode;
using drum_sim_ode_test::description;

namespace
{

std::map<std::string, double> productionReadyPose()
{
  const std::string path = std::string(DRUM_DESCRIPTION_DIR) + "/config/ready_pose.yaml";
  return drum_description::readReadyPoseFile(path);
}

}  // namespace

TEST(DemoTrajectory, BenchGrooveVisitsEveryDrumFourStrokesAtATime)
{
  const std::vector<DemoStroke> strokes = benchGroove(12.0);
  ASSERT_EQ(strokes.size(), 24u);
  std::map<std::string, int> per_drum;
  for (const DemoStroke& s : strokes)
    ++per_drum[s.drum];
  for (const char* code : { "SD", "HH", "CC", "RC", "T1", "T2" })
    EXPECT_EQ(per_drum[code], 4) << code;
}

TEST(DemoTrajectory, BenchGroovePlaysFromTheProductionReadyPoseWithOneHitPerStroke)
{
  const auto ready = productionReadyPose();
  const std::vector<DemoStroke> strokes = benchGroove(12.0);
  const JointTrajectory trajectory = makeDemoTrajectory(description().urdf, description().kit, ready, strokes);
  Simulation sim(description().urdf, description().kit, ready, {});
  sim.setTrajectory(trajectory, 0);
  const int64_t end = trajectory.points.back().time_from_start_ns + 500000000;
  while (sim.timeNs() < end)
    sim.step();
  ASSERT_EQ(sim.hits().size(), strokes.size());
  for (std::size_t i = 0; i < strokes.size(); ++i)
  {
    EXPECT_EQ(sim.hits()[i].drum, strokes[i].drum) << "stroke " << i;
    // The demo's reference reaches the bottom of the stroke at its time; the tip meets the surface before it.
    EXPECT_LT(sim.hits()[i].stamp_ns * 1e-9, strokes[i].time + 1e-3) << "stroke " << i;
    EXPECT_GT(sim.hits()[i].stamp_ns * 1e-9, strokes[i].time - 0.1) << "stroke " << i;
  }
}
