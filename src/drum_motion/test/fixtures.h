// The robot, kit, primitives and parameters the planner tests share (the committed files).
#pragma once

#include "drum_description/description.h"
#include "drum_motion/strike_planner.h"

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

}  // namespace test_fixtures
