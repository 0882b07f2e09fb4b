// Parameters: defaults, types and ranges, and messages that name the parameter by its resolved name.
#include "drum_description/parameters.h"

#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

using drum_description::ParameterError;
using drum_description::Parameters;

namespace
{

std::string errorOf(const std::function<void()>& read)
{
  try
  {
    read();
  }
  catch (const ParameterError& e)
  {
    return e.what();
  }
  return "";
}

const Parameters kParams({ { "rate", 50 },
                           { "gain", 2.5 },
                           { "solver", std::string("quick") },
                           { "on", true },
                           { "topics", std::vector<std::string>{ "/a", "b" } },
                           { "odd", std::monostate() },
                           { "camera/rate", 10.0 },
                           { "camera/size", 32 },
                           { "ready_pose/j1", 0.5 },
                           { "ready_pose/j2/x", 1 } },
                         "/drum_sim");

}  // namespace

TEST(Parameters, ReadsEachTypeAndTheDefaultsOfUnsetOnes)
{
  EXPECT_EQ(kParams.number("rate", 0.0, 0.0, 100.0), 50.0);  // an integer is a number
  EXPECT_EQ(kParams.number("gain", 0.0, 0.0, 100.0), 2.5);
  EXPECT_EQ(kParams.number("unset", 7.0, 0.0, 1.0), 7.0);  // the fallback is not range-checked
  EXPECT_EQ(kParams.integer("camera/size", 0, 1, 64), 32);
  EXPECT_EQ(kParams.text("solver", "dantzig"), "quick");
  EXPECT_EQ(kParams.text("unset", "dantzig"), "dantzig");
  EXPECT_TRUE(kParams.flag("on", false));
  EXPECT_EQ(kParams.texts("topics"), (std::vector<std::string>{ "/a", "b" }));
  EXPECT_TRUE(kParams.texts("unset").empty());
  EXPECT_TRUE(kParams.has("camera/rate"));
  EXPECT_FALSE(kParams.has("camera"));
}

TEST(Parameters, NamesTheParameterAndTheProblem)
{
  EXPECT_EQ(errorOf([] { kParams.number("solver", 0.0, 0.0, 1.0); }), "parameter /drum_sim/solver must be a number");
  EXPECT_EQ(errorOf([] { kParams.number("rate", 0.0, 0.0, 10.0); }),
            "parameter /drum_sim/rate = 50.000000 must lie in [0.000000, 10.000000]");
  EXPECT_EQ(errorOf([] { kParams.integer("gain", 0, 0, 10); }), "parameter /drum_sim/gain must be an integer");
  EXPECT_EQ(errorOf([] { kParams.integer("camera/size", 0, 64, 128); }),
            "parameter /drum_sim/camera/size = 32 must lie in [64, 128]");
  EXPECT_EQ(errorOf([] { kParams.flag("rate", false); }), "parameter /drum_sim/rate must be true or false");
  EXPECT_EQ(errorOf([] { kParams.text("odd", ""); }), "parameter /drum_sim/odd must be a string");
  EXPECT_EQ(errorOf([] { kParams.texts("odd"); }), "parameter /drum_sim/odd must be a list of strings");
  EXPECT_EQ(errorOf([] { kParams.requiredText("robot_description", "loaded by x"); }),
            "parameter /drum_sim/robot_description is missing or not a string (loaded by x)");
}

TEST(Parameters, ChildrenAreTheNamesOneLevelBelow)
{
  EXPECT_EQ(kParams.children("ready_pose"), (std::vector<std::string>{ "j1", "j2" }));
  EXPECT_EQ(kParams.children("camera"), (std::vector<std::string>{ "rate", "size" }));
  EXPECT_TRUE(kParams.children("rate").empty());
}

TEST(Parameters, ResolvesInTheRootNamespaceToo)
{
  const Parameters root({}, "/");
  EXPECT_EQ(root.where("robot_description"), "parameter /robot_description");
  EXPECT_EQ(root.resolve("/abs"), "/abs");
  EXPECT_EQ(kParams.resolve("camera/rate"), "/drum_sim/camera/rate");
}
