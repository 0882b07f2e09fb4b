// The description loader, from parameters (as the nodes read them) and from drum_description's files:
// what it returns and how each bad value is named.
#include "drum_description/description.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <string>

using drum_description::Description;
using drum_description::DescriptionError;
using drum_description::loadDescription;
using drum_description::loadDescriptionFiles;
using drum_description::Parameters;
using drum_description::ParameterValue;

namespace
{

const std::string kDir = DRUM_DESCRIPTION_DIR;

std::map<std::string, ParameterValue> goodValues()
{
  return { { "robot_description", drum_description::readTextFile(kDir + "/urdf/drummer.urdf", "URDF") },
           { "kit_description", drum_description::readTextFile(kDir + "/config/kit.yaml", "kit") },
           { "ready_pose/left_s0", -0.5 },
           { "ready_pose/head_pan", 0 },
           { "joint_limits/left_s0/max_acceleration", 6.0 },
           { "joint_limits/left_s0/has_acceleration_limits", true },
           { "joint_limits/head_pan/has_acceleration_limits", false } };
}

std::string errorOf(const std::map<std::string, ParameterValue>& values)
{
  try
  {
    loadDescription(Parameters(values, "/"));
  }
  catch (const std::exception& e)
  {
    return e.what();
  }
  return "";
}

std::string writeFile(const std::string& name, const std::string& text)
{
  const std::string path = testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

std::string fileErrorOf(const std::string& ready_pose, const std::string& joint_limits = "")
{
  try
  {
    loadDescriptionFiles(kDir + "/urdf/drummer.urdf", kDir + "/config/kit.yaml", ready_pose, joint_limits);
  }
  catch (const std::exception& e)
  {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(LoadDescription, FromParameters)
{
  const Description d = loadDescription(Parameters(goodValues(), "/"));
  EXPECT_NE(d.urdf.find("<robot"), std::string::npos);
  EXPECT_EQ(d.urdf_source, "parameter /robot_description");
  EXPECT_EQ(d.kit.drums().size(), 6u);
  EXPECT_EQ(d.ready_pose, (std::map<std::string, double>{ { "head_pan", 0.0 }, { "left_s0", -0.5 } }));
  EXPECT_EQ(d.max_acceleration, (std::map<std::string, double>{ { "left_s0", 6.0 } }));
  EXPECT_TRUE(loadDescription(Parameters(goodValues(), "/"), false).max_acceleration.empty());
}

TEST(LoadDescription, NamesTheParameterAndTheProblem)
{
  auto without = [](const std::string& name) {
    auto v = goodValues();
    v.erase(name);
    return v;
  };
  auto with = [](const std::string& name, ParameterValue value) {
    auto v = goodValues();
    v[name] = std::move(value);
    return v;
  };
  EXPECT_EQ(errorOf(without("robot_description")),
            "parameter /robot_description is missing or not a string "
            "(drum_description/launch/description.launch loads it)");
  EXPECT_EQ(errorOf(with("robot_description", 3)),
            "parameter /robot_description is missing or not a string "
            "(drum_description/launch/description.launch loads it)");
  EXPECT_EQ(errorOf(with("robot_description", std::string(" \n"))),
            "parameter /robot_description is empty (drum_description/launch/description.launch loads it)");
  EXPECT_EQ(errorOf(without("kit_description")),
            "parameter /kit_description is missing or not a string "
            "(drum_description/launch/description.launch loads it)");
  EXPECT_NE(errorOf(with("kit_description", std::string("drums: 3\n"))).find("kit_description"), std::string::npos);
  EXPECT_EQ(errorOf(with("ready_pose/left_s0", std::string("up"))), "parameter /ready_pose/left_s0 must be a number");
  EXPECT_EQ(errorOf(with("ready_pose/left_s1/x", 1.0)), "parameter /ready_pose/left_s1 must be a number");
  EXPECT_EQ(errorOf(with("ready_pose/left_s0", NAN)).find("parameter /ready_pose/left_s0 = nan must lie in"), 0u);
  auto no_pose = goodValues();
  no_pose.erase("ready_pose/left_s0");
  no_pose.erase("ready_pose/head_pan");
  EXPECT_EQ(errorOf(no_pose),
            "parameter /ready_pose is missing or not a map joint -> angle (description.launch "
            "loads config/ready_pose.yaml)");
  no_pose["ready_pose"] = 1.0;  // a number, not a map
  EXPECT_EQ(errorOf(no_pose),
            "parameter /ready_pose is missing or not a map joint -> angle (description.launch "
            "loads config/ready_pose.yaml)");
  EXPECT_EQ(errorOf(with("joint_limits/left_s0/max_acceleration", std::string("fast"))),
            "parameter /joint_limits/left_s0/max_acceleration must be a number");
  EXPECT_EQ(errorOf(with("joint_limits/left_s0/max_acceleration", 0)),
            "parameter /joint_limits/left_s0/max_acceleration must be positive");
}

TEST(LoadDescriptionFiles, TheRepositorysFiles)
{
  const Description d = loadDescriptionFiles(kDir + "/urdf/drummer.urdf", kDir + "/config/kit.yaml",
                                             kDir + "/config/ready_pose.yaml", kDir + "/config/joint_limits.yaml");
  EXPECT_EQ(d.urdf_source, kDir + "/urdf/drummer.urdf");
  EXPECT_EQ(d.ready_pose.size(), 15u);
  EXPECT_EQ(d.max_acceleration.size(), 15u);
  EXPECT_EQ(d.max_acceleration.at("left_s0"), 6.0);
  EXPECT_TRUE(
      loadDescriptionFiles(kDir + "/urdf/drummer.urdf", kDir + "/config/kit.yaml", kDir + "/config/ready_pose.yaml", "")
          .max_acceleration.empty());
}

TEST(LoadDescriptionFiles, NamesTheFileThePlaceAndTheProblem)
{
  EXPECT_EQ(fileErrorOf("/nonexistent/ready_pose.yaml").find("/nonexistent/ready_pose.yaml"), 0u);
  const std::string list = writeFile("list.yaml", "- 1\n- 2\n");
  EXPECT_EQ(fileErrorOf(list), list + ": expected a map joint name -> radians");
  const std::string word = writeFile("word.yaml", "left_s0: 0.1\nleft_s1: up\n");
  EXPECT_EQ(fileErrorOf(word), word + ":2:10: the angle of 'left_s1' must be a number");
  const std::string pose = writeFile("pose.yaml", "left_s0: 0.1\n");
  const std::string limits = writeFile("limits.yaml", "joint_limits:\n  left_s0: {max_acceleration: -2}\n");
  EXPECT_EQ(fileErrorOf(pose, limits), limits + ":2:31: max_acceleration of 'left_s0' must be a positive number");
  const std::string flat = writeFile("flat.yaml", "left_s0: 1\n");
  EXPECT_EQ(fileErrorOf(pose, flat), flat + ": expected a 'joint_limits' map");
  try
  {
    loadDescriptionFiles("/nonexistent.urdf", kDir + "/config/kit.yaml", pose, "");
    FAIL();
  }
  catch (const DescriptionError& e)
  {
    EXPECT_STREQ(e.what(), "/nonexistent.urdf: cannot open the URDF");
  }
}
