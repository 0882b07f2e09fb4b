// The four nodelets load by name through pluginlib, as `nodelet load` and `nodelet standalone` find them: each
// package's nodelet_plugins.xml names a library that holds the class (trial_pipeline links the classes instead).
#include <nodelet/nodelet.h>
#include <pluginlib/class_loader.hpp>

#include <gtest/gtest.h>

#include <string>

namespace
{

class NodeletPlugins : public ::testing::TestWithParam<std::string>
{
};

TEST_P(NodeletPlugins, LoadsByItsName)
{
  pluginlib::ClassLoader<nodelet::Nodelet> loader("nodelet", "nodelet::Nodelet");
  ASSERT_TRUE(loader.isClassAvailable(GetParam())) << GetParam() << " is declared by no nodelet_plugins.xml";
  EXPECT_NE(loader.createUniqueInstance(GetParam()), nullptr);
}

INSTANTIATE_TEST_SUITE_P(Pipeline, NodeletPlugins,
                         ::testing::Values("drum_audio/SynthNodelet", "drum_sim_ode/SimNodelet",
                                           "drum_recording/TrialRecorderNodelet", "drum_motion/PlannerNodelet"));

}  // namespace
