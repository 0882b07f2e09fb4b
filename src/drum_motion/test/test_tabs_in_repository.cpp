// Every tab in tabs/ is playable: planned, then checked by forward kinematics (no simulator): the tip
// crosses the surface within 0.5 ms of every beat, touches no drum elsewhere, and every joint stays inside
// its position, velocity and acceleration limits. Prints the figures over all tabs.
#include "drum_motion/plan_check.h"
#include "fixtures.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>

using namespace drum_motion;

namespace
{
std::vector<std::string> tabPaths()
{
  std::vector<std::string> paths;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(TABS_DIR))
    if (entry.path().extension() == ".tab")
      paths.push_back(entry.path().string());
  std::sort(paths.begin(), paths.end());
  return paths;
}

// The figures over every tab, printed once the suite has run.
struct Totals
{
  std::size_t tabs = 0, beats = 0;
  double max_error = 0.0, error_sum = 0.0, clearance = INFINITY, velocity = 0.0, acceleration = 0.0, depth = 0.0;
  double inside = 0.0;
};
}  // namespace

class TabInRepository : public ::testing::TestWithParam<std::string>
{
protected:
  static void TearDownTestSuite()
  {
    const Totals& t = totals;
    std::printf(
        "all %zu tabs, %zu beats: onset error max %.3g us, mean %.3g us; position margin %.3f rad; "
        "velocity %.0f%%, acceleration %.0f%% of the limits; planned dip %.1f mm for %.0f ms at most\n",
        t.tabs, t.beats, 1e6 * t.max_error, t.beats ? 1e6 * t.error_sum / t.beats : 0.0, t.clearance,
        100.0 * t.velocity, 100.0 * t.acceleration, 1000.0 * t.depth, 1000.0 * t.inside);
  }
  static Totals totals;
};
Totals TabInRepository::totals;

TEST(TabsInRepository, ThereAreAtLeastTwelve)
{
  EXPECT_GE(tabPaths().size(), 12u);
}

TEST_P(TabInRepository, PlaysOnTimeInsideTheLimits)
{
  const std::string& path = GetParam();
  const StrikePlanner& planner = test_fixtures::planner();
  const drum_tabs::Tab tab = drum_tabs::parseTabFile(path, planner.model().kit());
  const PlanCheckResult fk = test_fixtures::checkEveryWay(planner.plan(tab));
  for (const std::string& problem : fk.problems)
    ADD_FAILURE() << problem;
  EXPECT_EQ(fk.matched, tab.beats.size());
  EXPECT_EQ(fk.hits.size(), tab.beats.size());
  EXPECT_LE(fk.max_timing_error, 5e-4);
  Totals& t = totals;
  ++t.tabs;
  t.beats += fk.matched;
  t.max_error = std::max(t.max_error, fk.max_timing_error);
  t.error_sum += fk.mean_timing_error * static_cast<double>(fk.matched);
  t.clearance = std::min(t.clearance, fk.min_position_clearance);
  t.velocity = std::max(t.velocity, fk.max_velocity_ratio);
  t.acceleration = std::max(t.acceleration, fk.max_acceleration_ratio);
  t.depth = std::max(t.depth, fk.max_depth);
  t.inside = std::max(t.inside, fk.max_time_inside);
  std::printf("%-24s %3zu beats  max error %.2g us  position margin %.3f rad  velocity %3.0f%%  acceleration %3.0f%%\n",
              path.substr(path.rfind('/') + 1).c_str(), fk.matched, 1e6 * fk.max_timing_error,
              fk.min_position_clearance, 100.0 * fk.max_velocity_ratio, 100.0 * fk.max_acceleration_ratio);
}

// One case per tab, named after its file (grooves/shuffle_84.tab -> grooves_shuffle_84).
INSTANTIATE_TEST_SUITE_P(Tabs, TabInRepository, ::testing::ValuesIn(tabPaths()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           std::string name = info.param.substr(std::string(TABS_DIR).size());
                           name = name.substr(0, name.rfind('.'));
                           for (char& c : name)
                             if (!std::isalnum(static_cast<unsigned char>(c)))
                               c = '_';
                           return name.substr(name.find_first_not_of('_'));
                         });
