// The ODE world built from the URDF and the kit: bodies, hinges, poses, drums, dynamics.
#include "drum_sim_ode/robot_world.h"

#include "fixtures.h"

#include <drum_description/stick_chain.h>
#include <gtest/gtest.h>

#include <random>

using drum_sim_ode::JointInfo;
using drum_sim_ode::ModelError;
using drum_sim_ode::RobotWorld;
using drum_sim_ode::WorldParams;
using drum_sim_ode_test::description;

namespace
{
const std::vector<std::string> kArm = { "s0", "s1", "e0", "e1", "w0", "w1", "w2" };

std::vector<double> readyAngles(const RobotWorld& world)
{
  std::vector<double> q;
  for (const JointInfo& j : world.joints())
    q.push_back(description().ready.at(j.name));
  return q;
}
}  // namespace

TEST(RobotWorld, HasOneBodyPerMovingLinkGroupAndOneHingePerRevoluteJoint)
{
  const RobotWorld world(description().urdf, description().kit, WorldParams{});
  std::vector<std::string> expected;
  for (const std::string side : { "left", "right" })
    for (const std::string& j : kArm)
      expected.push_back(side + "_" + j);
  expected.push_back("head_pan");
  ASSERT_EQ(world.joints().size(), expected.size());
  for (std::size_t j = 0; j < expected.size(); ++j)
    EXPECT_EQ(world.joints()[j].name, expected[j]);
  ASSERT_EQ(world.bodies().size(), 15u);  // 7 per arm and the head

  // What is merged into which body: test_body_tree.cpp. Here, the world that ODE gets from it.
  EXPECT_EQ(world.groups().size(), 3u);

  ASSERT_EQ(world.tips().size(), 2u);
  EXPECT_EQ(world.groups()[0].tips, std::vector<int>{ 0 });  // the left arm's island holds the left tip
}

TEST(RobotWorld, DrumsStandAtTheirKitPoses)
{
  const RobotWorld world(description().urdf, description().kit, WorldParams{});
  ASSERT_EQ(world.drums().size(), description().kit.drums().size());
  for (std::size_t d = 0; d < world.drums().size(); ++d)
  {
    const auto& kit = description().kit.drums()[d];
    EXPECT_EQ(world.drums()[d].code, kit.code);
    EXPECT_NEAR((world.drums()[d].pose.p - KDL::Vector(kit.position[0], kit.position[1], kit.position[2])).Norm(), 0.0,
                1e-12);
    EXPECT_DOUBLE_EQ(world.drums()[d].restitution, kit.restitution);
  }
}

TEST(RobotWorld, BodiesSitWhereKdlPutsTheLinksAndHingesMeasureTheAngles)
{
  RobotWorld world(description().urdf, description().kit, WorldParams{});
  const drum_description::StickChain left(description().urdf, "left"), right(description().urdf, "right");
  std::mt19937 rng(7);
  for (int trial = 0; trial < 5; ++trial)
  {
    std::vector<double> q;
    for (const JointInfo& j : world.joints())
      q.push_back(std::uniform_real_distribution<double>(j.lower + 0.1, j.upper - 0.1)(rng));
    world.setPositions(q);
    // One tiny ODE step with every motor holding, then the angles as the ODE hinges measure them.
    for (std::size_t j = 0; j < q.size(); ++j)
      world.setMotor(static_cast<int>(j), 0.0, 1e6);
    world.step(1e-9);
    std::vector<double> measured(q.size()), rate(q.size());
    world.readJoints(measured.data(), rate.data());
    for (std::size_t j = 0; j < q.size(); ++j)
    {
      EXPECT_NEAR(measured[j], q[j], 1e-9) << world.joints()[j].name;
      EXPECT_NEAR(rate[j], 0.0, 1e-6);
    }
    for (const drum_description::StickChain* chain : { &left, &right })
    {
      KDL::JntArray qa(chain->size());
      for (unsigned int i = 0; i < chain->size(); ++i)
        qa(i) = q[world.jointIndex(chain->jointNames()[i])];
      const std::string tip = chain->jointNames()[0].substr(0, chain->jointNames()[0].find('_')) + "_stick_tip";
      const KDL::Frame expected = chain->forward(qa);
      const KDL::Frame actual = world.linkPose(world.linkIndex(tip));
      EXPECT_LT((expected.p - actual.p).Norm(), 1e-9) << tip;
      EXPECT_LT(KDL::diff(expected.M, actual.M).Norm(), 1e-9) << tip;
      EXPECT_LT((world.tipPosition(tip[0] == 'l' ? 0 : 1) - expected.p).Norm(), 1e-9);
    }
  }
}

TEST(RobotWorld, InverseDynamicsAgreesWithTheOdeSolver)
{
  // From rest, one ODE step with every motor asked for a velocity: the torques ODE's solver finds for that
  // acceleration are what recursive Newton-Euler gives for it.
  RobotWorld world(description().urdf, description().kit, WorldParams{});
  world.setPositions(readyAngles(world));
  const double dt = 0.001;
  const std::size_t n = world.joints().size();
  std::vector<double> qd(n, 0.0), qdd(n), tau(n);
  for (std::size_t j = 0; j < n; ++j)
  {
    const double v = 0.002 * (static_cast<double>(j % 5) - 2.0);
    qdd[j] = v / dt;
    world.setMotor(static_cast<int>(j), v, 1e6);
  }
  world.inverseDynamics(qd.data(), qdd.data(), tau.data());
  world.step(dt);
  for (std::size_t j = 0; j < n; ++j)
    EXPECT_NEAR(world.constraintTorque(static_cast<int>(j)), tau[j], 1e-3 * (1.0 + std::abs(tau[j])))
        << world.joints()[j].name;
  // At rest, Newton-Euler's torques are the gravity torques (negated).
  std::vector<double> zero(n, 0.0), gravity(n);
  world.setPositions(readyAngles(world));
  world.inverseDynamics(zero.data(), zero.data(), tau.data());
  world.gravityTorques(gravity.data());
  for (std::size_t j = 0; j < n; ++j)
    EXPECT_NEAR(tau[j], -gravity[j], 1e-9);
  EXPECT_LT(tau[world.jointIndex("left_s1")], -20.0);  // the shoulder carries the arm
}

TEST(RobotWorld, ProblemsNameTheirSource)
{
  auto message = [](const std::string& urdf) {
    try
    {
      RobotWorld world(urdf, description().kit, WorldParams{}, "bad.urdf");
    }
    catch (const ModelError& e)
    {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message("<robot name='x'><link name='a'/><joint").find("bad.urdf"), std::string::npos);
  auto edited = [](const std::string& from, const std::string& to) {
    std::string urdf = description().urdf;
    urdf.replace(urdf.find(from), from.size(), to);
    return urdf;
  };
  EXPECT_NE(
      message(edited("name=\"left_e1\" type=\"revolute\"", "name=\"left_e1\" type=\"prismatic\"")).find("left_e1"),
      std::string::npos);
  EXPECT_NE(message(edited("<sphere radius=\"0.009\"/></geometry></collision>",
                           "<box size=\"0.01 0.01 0.01\"/></geometry></collision>"))
                .find("left_stick_tip"),
            std::string::npos);

  drum_description::Kit kit = drum_description::Kit::fromString(
      "frame: left_wrist\ndrums:\n  - {code: SD, name: snare, stick: right, position: [0.6, 0, 0], radius: 0.1,"
      " shell_depth: 0.1, colour: [1, 0, 0], restitution: 0.5, synth: {voice: snare, pitch_hz: 200, decay_s: 0.3}}\n",
      "kit");
  try
  {
    RobotWorld world(description().urdf, kit, WorldParams{});
    FAIL() << "a kit on a moving link was accepted";
  }
  catch (const ModelError& e)
  {
    EXPECT_NE(std::string(e.what()).find("kit_description"), std::string::npos) << e.what();
  }
}
