// Every tab in tabs/ is playable: planned, then checked by forward kinematics (no simulator): the tip
// crosses the surface within 0.5 ms of every beat, touches no drum elsewhere, and every joint stays inside
// its position, velocity and acceleration limits. Prints the figures over all tabs.
#include "drum_motion/plan_check.h"
#include "fixtures.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

using namespace drum_motion;

TEST(TabsInRepository, EveryTabPlaysOnTimeInsideTheLimits)
{
  std::vector<std::string> paths;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(TABS_DIR))
    if (entry.path().extension() == ".tab")
      paths.push_back(entry.path().string());
  std::sort(paths.begin(), paths.end());
  EXPECT_GE(paths.size(), 12u);

  const StrikePlanner& planner = test_fixtures::planner();
  std::size_t beats = 0;
  double max_error = 0.0, error_sum = 0.0, clearance = INFINITY, velocity = 0.0, acceleration = 0.0, depth = 0.0;
  double inside = 0.0;
  for (const std::string& path : paths)
  {
    SCOPED_TRACE(path);
    try
    {
      const Tab tab = parseTabFile(path, planner.model().kit());
      const PlanCheckResult fk = checkPlan(planner.model(), planner.plan(tab));
      for (const std::string& problem : fk.problems)
        ADD_FAILURE() << problem;
      EXPECT_EQ(fk.matched, tab.beats.size());
      EXPECT_EQ(fk.hits.size(), tab.beats.size());
      EXPECT_LE(fk.max_timing_error, 5e-4);
      beats += fk.matched;
      max_error = std::max(max_error, fk.max_timing_error);
      error_sum += fk.mean_timing_error * static_cast<double>(fk.matched);
      clearance = std::min(clearance, fk.min_position_clearance);
      velocity = std::max(velocity, fk.max_velocity_ratio);
      acceleration = std::max(acceleration, fk.max_acceleration_ratio);
      depth = std::max(depth, fk.max_depth);
      inside = std::max(inside, fk.max_time_inside);
      std::printf(
          "%-24s %3zu beats  max error %.2g us  position margin %.3f rad  velocity %3.0f%%  "
          "acceleration %3.0f%%\n",
          path.substr(path.rfind('/') + 1).c_str(), fk.matched, 1e6 * fk.max_timing_error, fk.min_position_clearance,
          100.0 * fk.max_velocity_ratio, 100.0 * fk.max_acceleration_ratio);
    }
    catch (const std::exception& e)
    {
      ADD_FAILURE() << e.what();
    }
  }
  std::printf(
      "all %zu tabs, %zu beats: onset error max %.3g us, mean %.3g us; position margin %.3f rad; "
      "velocity %.0f%%, acceleration %.0f%% of the limits; planned dip %.1f mm for %.0f ms at most\n",
      paths.size(), beats, 1e6 * max_error, beats ? 1e6 * error_sum / beats : 0.0, clearance, 100.0 * velocity,
      100.0 * acceleration, 1000.0 * depth, 1000.0 * inside);
}
