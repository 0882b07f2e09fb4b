// The robot, kit, primitives and parameters the planner tests share (the committed files).
#pragma once

#include "drum_description/description.h"
#include "drum_motion/plan_check.h"
#include "drum_motion/strike_planner.h"

#include <gtest/gtest.h>

#include <memory>
#include <string>

namespace test_fixtures
{

inline std::string descriptionFile(const std::string& name)
{
  return std::string(DRUM_DESCRIPTION_DIR) + "/" + name;
}
inline std::string motionFile(const std::string& name)
{
  return std::string(DRUM_MOTION_DIR) + "/" + name;
}

inline std::string readFile(const std::string& path)
{
  return drum_description::readTextFile(path, "file");
}

inline std::shared_ptr<const drum_motion::DrummerModel> model()
{
  static const auto m = std::make_shared<const drum_motion::DrummerModel>(drum_motion::DrummerModel::fromFiles(
      descriptionFile("urdf/drummer.urdf"), descriptionFile("config/kit.yaml"),
      descriptionFile("config/ready_pose.yaml"), descriptionFile("config/joint_limits.yaml")));
  return m;
}

inline const drum_motion::MotionPrimitives& primitives()
{
  static const auto p = drum_motion::MotionPrimitives::fromFile(motionFile("config/primitives.yaml"));
  return p;
}

inline drum_motion::PlannerParams params()
{
  return drum_motion::PlannerParams::fromFile(motionFile("config/planner.yaml"));
}

// The planner with the committed configuration (built once: it precomputes every stroke).
inline const drum_motion::StrikePlanner& planner()
{
  static const drum_motion::StrikePlanner p(model(), primitives(), params());
  return p;
}

inline drum_tabs::Tab tab(const std::string& text, const std::string& source = "test.tab")
{
  return drum_tabs::parseTab(text, source, model()->kit());
}

// checkPlan of a plan, after checking that it finds what a check of every step finds (it skips the steps at which
// the tip cannot yet reach a drum).
inline drum_motion::PlanCheckResult checkEveryWay(const drum_motion::StrikePlan& plan)
{
  const drum_motion::PlanCheckResult skipping = drum_motion::checkPlan(*model(), plan);
  const drum_motion::PlanCheckResult every = drum_motion::checkPlan(*model(), plan, 5e-4, 5e-4, false);
  EXPECT_EQ(skipping.problems, every.problems);
  EXPECT_EQ(skipping.hits.size(), every.hits.size());
  for (std::size_t i = 0; i < std::min(skipping.hits.size(), every.hits.size()); ++i)
  {
    const drum_motion::DetectedHit &a = skipping.hits[i], &b = every.hits[i];
    EXPECT_TRUE(a.time == b.time && a.drum == b.drum && a.stick == b.stick && a.speed == b.speed &&
                a.depth == b.depth && a.time_inside == b.time_inside && a.through_surface == b.through_surface)
        << "hit " << i << ": " << a.drum << " at " << a.time << " s, every step: " << b.drum << " at " << b.time;
  }
  return skipping;
}

}  // namespace test_fixtures
