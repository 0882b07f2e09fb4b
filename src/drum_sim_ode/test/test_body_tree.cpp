// The URDF as rigid bodies, without ODE: the order of the joints, which links merge into which body, the merged
// masses, the static environment, the stick tips, and the problems a URDF can have.
#include "drum_sim_ode/body_tree.h"

#include "fixtures.h"

#include <gtest/gtest.h>

using drum_sim_ode::BodyTree;
using drum_sim_ode::buildBodyTree;
using drum_sim_ode::JointInfo;
using drum_sim_ode::ModelError;
using drum_sim_ode_test::description;

namespace
{
const BodyTree& tree()
{
  static const BodyTree t = buildBodyTree(description().urdf, "drummer.urdf");
  return t;
}

const JointInfo& joint(const std::string& name)
{
  for (const JointInfo& j : tree().joints)
    if (j.name == name)
      return j;
  throw std::out_of_range(name);
}

std::string problemOf(const std::string& from, const std::string& to)
{
  std::string urdf = description().urdf;
  urdf.replace(urdf.find(from), from.size(), to);
  try
  {
    buildBodyTree(urdf, "bad.urdf");
  }
  catch (const ModelError& e)
  {
    return e.what();
  }
  return "(no error)";
}
}  // namespace

TEST(BodyTree, TheArmsComeFirstThenTheHeadEachJointMovingItsOwnBody)
{
  std::vector<std::string> expected;
  for (const std::string side : { "left", "right" })
    for (const std::string j : { "s0", "s1", "e0", "e1", "w0", "w1", "w2" })
      expected.push_back(side + "_" + j);
  expected.push_back("head_pan");
  ASSERT_EQ(tree().joints.size(), expected.size());
  ASSERT_EQ(tree().bodies.size(), expected.size());
  for (std::size_t j = 0; j < expected.size(); ++j)
  {
    EXPECT_EQ(tree().joints[j].name, expected[j]);
    EXPECT_EQ(tree().joints[j].body, static_cast<int>(j));
    EXPECT_EQ(tree().parent_joint_of_body[j], static_cast<int>(j));
  }
}

TEST(BodyTree, LinksFixedToAMovingLinkMergeIntoItsBodyWithTheirMasses)
{
  const auto& wrist = tree().bodies[joint("right_w2").body];
  EXPECT_EQ(wrist.link, "right_wrist");
  EXPECT_EQ(wrist.links, (std::vector<std::string>{ "right_wrist", "right_hand", "right_gripper_base", "right_stick",
                                                    "right_stick_tip" }));
  EXPECT_NEAR(wrist.mass, 0.35093 + 0.19125 + 0.3 + 0.05, 1e-9);
  EXPECT_NEAR(tree().bodies[joint("left_s1").body].mass, 3.22698, 1e-9);
}

TEST(BodyTree, LinksFixedToTheBaseAreStatic)
{
  for (const std::string link : { "base", "pedestal", "torso", "left_arm_mount", "right_arm_mount" })
    EXPECT_EQ(tree().links[tree().link_index.at(link)].body, -1) << link;
  EXPECT_EQ(joint("left_s0").parent_body, -1);
}

TEST(BodyTree, JointsKeepTheirUrdfLimits)
{
  EXPECT_DOUBLE_EQ(joint("left_s1").lower, -2.147);
  EXPECT_DOUBLE_EQ(joint("left_s1").upper, 1.047);
  EXPECT_DOUBLE_EQ(joint("left_s1").effort_limit, 50.0);
  EXPECT_DOUBLE_EQ(joint("right_w1").effort_limit, 15.0);
}

TEST(BodyTree, EachStickTipIsTheSphereOnItsTipLink)
{
  ASSERT_EQ(tree().tips.size(), 2u);
  EXPECT_EQ(tree().tips[0].stick, "left");
  EXPECT_EQ(tree().tips[1].stick, "right");
  EXPECT_EQ(tree().tips[1].body, joint("right_w2").body);
  EXPECT_DOUBLE_EQ(tree().tips[0].radius, 0.009);
}

TEST(BodyTree, AJointThatIsNotAHingeIsRefusedByName)
{
  const std::string problem = problemOf("name=\"left_e1\" type=\"revolute\"", "name=\"left_e1\" type=\"prismatic\"");
  EXPECT_NE(problem.find("bad.urdf"), std::string::npos) << problem;
  EXPECT_NE(problem.find("left_e1"), std::string::npos) << problem;
}

TEST(BodyTree, AStickTipWithoutItsSphereIsRefused)
{
  const std::string problem = problemOf("<sphere radius=\"0.009\"/></geometry></collision>",
                                        "<box size=\"0.01 0.01 0.01\"/></geometry></collision>");
  EXPECT_NE(problem.find("stick_tip"), std::string::npos) << problem;
}
