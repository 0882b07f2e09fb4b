// drum_description's config/joint_limits.yaml: derived from the URDF's dynamics by jointLimitsYaml and up to
// date with the URDF and the committed primitives; the derivation on a joint whose answer is known, and the
// committed limits against the arm's inertia at every configuration the kit needs.
#include "drum_motion/joint_dynamics.h"
#include "fixtures.h"

#include <gtest/gtest.h>
#include <kdl/chaindynparam.hpp>

#include <cmath>
#include <fstream>
#include <sstream>

using namespace drum_motion;
using test_fixtures::descriptionFile;
using test_fixtures::model;
using test_fixtures::primitives;
using test_fixtures::readFile;

TEST(JointLimits, TheCommittedFileIsWhatTheDynamicsGive)
{
  const std::string urdf = readFile(descriptionFile("urdf/drummer.urdf"));
  EXPECT_EQ(readFile(descriptionFile("config/joint_limits.yaml")), jointLimitsYaml(*model(), urdf))
      << "regenerate it: rosrun drum_motion make_joint_limits (then the primitives, ready pose and stroke limits)";
}

TEST(JointLimits, OneJointGetsItsEffortOverItsInertiaAndTheMargin)
{
  // A rod of 2 kg whose centre of mass is 0.3 m from the axis: I = 0.02 + 2 * 0.09 = 0.2 kg m^2.
  KDL::Chain chain;
  chain.addSegment(
      KDL::Segment(KDL::Joint(KDL::Joint::RotZ), KDL::Frame::Identity(),
                   KDL::RigidBodyInertia(2.0, KDL::Vector(0.3, 0.0, 0.0), KDL::RotationalInertia(0.0, 0.0, 0.02))));
  AccelerationDerivation options;
  options.torque_margin = 2.0;
  options.rounding = 0.5;
  const auto limits = deriveAccelerationLimits(chain, { "j" }, { 15.0 }, { KDL::JntArray(1) }, options);
  ASSERT_EQ(limits.size(), 1u);
  EXPECT_NEAR(limits[0].inertia, 0.2, 1e-12);
  EXPECT_DOUBLE_EQ(limits[0].max_acceleration, 37.5);  // 15 / (2 * 0.2), already on the 0.5 grid
  options.rounding = 10.0;
  EXPECT_DOUBLE_EQ(
      deriveAccelerationLimits(chain, { "j" }, { 15.0 }, { KDL::JntArray(1) }, options)[0].max_acceleration,
      30.0);  // rounded down
}

TEST(JointLimits, BadInputIsNamed)
{
  KDL::Chain chain;
  chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ), KDL::Frame::Identity(),
                                KDL::RigidBodyInertia(1.0, KDL::Vector(0.1, 0.0, 0.0))));
  EXPECT_THROW(deriveAccelerationLimits(chain, { "j" }, { 0.0 }, { KDL::JntArray(1) }), std::invalid_argument);
  EXPECT_THROW(deriveAccelerationLimits(chain, { "j" }, { 1.0 }, {}), std::invalid_argument);
  EXPECT_THROW(deriveAccelerationLimits(chain, { "j", "k" }, { 1.0, 1.0 }, { KDL::JntArray(1) }),
               std::invalid_argument);
}

// The committed primitives' poses (contact and start of every mark) and the ready pose: the poses the
// planner actually strikes from. Their inertia is that of the contact poses the limits were derived over,
// give or take the few per cent the start poses add, which the margin covers.
TEST(JointLimits, EachJointsOwnInertiaTakesAboutItsShareOfTheEffortAtThePlannersPoses)
{
  const AccelerationDerivation options;
  for (const Arm* arm : { &model()->left(), &model()->right() })
  {
    std::vector<KDL::JntArray> poses{ arm->ready() };
    for (const auto& [code, p] : primitives().all())
      if (p.stick == arm->side())
      {
        poses.push_back(p.contact);
        for (drum_tabs::Mark mark : kMarks)
          poses.push_back(p.startPose(mark));
      }
    KDL::ChainDynParam dynamics(arm->chain().chain(), KDL::Vector(0.0, 0.0, -9.81));
    KDL::JntSpaceInertiaMatrix mass(arm->size());
    for (const KDL::JntArray& q : poses)
    {
      ASSERT_GE(dynamics.JntToMass(q, mass), 0);
      for (unsigned int i = 0; i < arm->size(); ++i)
        EXPECT_LE(mass(i, i) * arm->limits()[i].acceleration * options.torque_margin / arm->chain().limits()[i].effort,
                  1.1)
            << arm->limits()[i].name;
    }
  }
}
