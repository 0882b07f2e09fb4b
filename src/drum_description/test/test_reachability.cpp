// Every drum's playing-surface centre can be struck by its stick: the tip on the centre, the stick
// pointing down onto the surface, every joint inside its limits with margin.
#include "drum_description/description.h"
#include "drum_description/kit.h"
#include "drum_description/stick_chain.h"

#include <gtest/gtest.h>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>

using drum_description::Kit;
using drum_description::StickChain;

namespace
{
const std::string kDir = DRUM_DESCRIPTION_DIR;
constexpr double kMargin = 0.1;    // rad from every joint limit
constexpr double kMinTilt = 0.17;  // the stick points at least 10 degrees below the horizontal

std::string readFile(const std::string& path)
{
  return drum_description::readTextFile(path, "file");
}

void expectSameBits(const KDL::Frame& frame, const KDL::Frame& expected, int configuration)
{
  for (int k = 0; k < 3; ++k)
    EXPECT_EQ(frame.p(k), expected.p(k)) << "configuration " << configuration;
  for (int k = 0; k < 9; ++k)
    EXPECT_EQ(frame.M.data[k], expected.M.data[k]) << "configuration " << configuration;
}

}  // namespace

TEST(Reachability, EveryDrumCentreIsReachableStickDown)
{
  const std::string urdf = readFile(kDir + "/urdf/drummer.urdf");
  const Kit kit = Kit::fromFile(kDir + "/config/kit.yaml");
  const StickChain left(urdf, "left"), right(urdf, "right");
  ASSERT_EQ(kit.drums().size(), 6u);
  for (const auto& drum : kit.drums())
  {
    const StickChain& chain = drum.stick == "left" ? left : right;
    const KDL::Vector centre(drum.position[0], drum.position[1], drum.position[2]);
    const auto strike = drum_description::mostComfortableStrike(chain, centre, kMargin);
    ASSERT_TRUE(strike.has_value()) << drum.code << " is not reachable by the " << drum.stick << " stick";
    EXPECT_GE(strike->clearance, kMargin);
    EXPECT_GE(strike->attitude.tilt, kMinTilt);
    // Checked by forward kinematics, independently of the solver's own acceptance test.
    const KDL::Frame tip = chain.forward(strike->q);
    EXPECT_LT((tip.p - centre).Norm(), 1e-4) << drum.code;
    EXPECT_LT(tip.M.UnitX().z(), -std::sin(kMinTilt)) << drum.code << ": the stick does not point down";
    // ... and into the playing surface, whichever way the drum is tilted.
    const KDL::Vector normal = KDL::Rotation::RPY(drum.rpy[0], drum.rpy[1], drum.rpy[2]).UnitZ();
    EXPECT_LT(KDL::dot(tip.M.UnitX(), normal), -std::sin(kMinTilt))
        << drum.code << ": the stick does not meet the surface";
    std::printf("%s (%s stick): clearance %.3f rad at tilt %.2f heading %.2f roll %.2f\n", drum.code.c_str(),
                drum.stick.c_str(), strike->clearance, strike->attitude.tilt, strike->attitude.heading,
                strike->attitude.roll);
  }
}

TEST(StickChain, ForwardOfInverseReturnsTheTarget)
{
  const StickChain chain(readFile(kDir + "/urdf/drummer.urdf"), "right");
  ASSERT_EQ(chain.size(), 7u);
  EXPECT_EQ(chain.jointNames().front(), "right_s0");
  EXPECT_EQ(chain.jointNames().back(), "right_w2");
  const KDL::Frame target = drum_description::stickFrame(KDL::Vector(0.7, -0.3, 0.0), { 0.5, -0.3, 0.0 });
  const auto q = chain.inverse(target, chain.midRange(), 0.05);
  ASSERT_TRUE(q.has_value());
  const KDL::Twist error = KDL::diff(chain.forward(*q), target);
  EXPECT_LT(error.vel.Norm(), 1e-4);
  EXPECT_LT(error.rot.Norm(), 1e-3);
  // The stick (tip frame x) points down by the tilt.
  EXPECT_NEAR(chain.forward(*q).M.UnitX().z(), -std::sin(0.5), 1e-3);
}

TEST(StickChain, ForwardKinematicsIsKdlsSolver)
{
  const StickChain chain(readFile(kDir + "/urdf/drummer.urdf"), "left");
  KDL::ChainFkSolverPos_recursive solver(chain.chain());
  KDL::JntArray q = chain.midRange();
  for (int i = 0; i < 20; ++i)
  {
    q(i % 7) += 0.13 * i;
    KDL::Frame expected;
    solver.JntToCart(q, expected);
    // The same products, to the last bit (KDL's == allows an epsilon): the fixed segments' poses kept aside change
    // no plan.
    expectSameBits(chain.forward(q), expected, i);
  }
  EXPECT_THROW(chain.forward(KDL::JntArray(3)), drum_description::ChainError);
}

TEST(StickChain, TipJacobianIsKdlsSolversLinearRows)
{
  const StickChain chain(readFile(kDir + "/urdf/drummer.urdf"), "right");
  KDL::ChainJntToJacSolver solver(chain.chain());
  KDL::JntArray q = chain.midRange();
  for (int i = 0; i < 20; ++i)
  {
    q(i % 7) -= 0.11 * i;
    KDL::Jacobian expected(chain.size());
    solver.JntToJac(q, expected);
    KDL::Frame tip;
    const Eigen::Matrix3Xd jacobian = chain.tipJacobian(q, &tip);
    ASSERT_EQ(jacobian.cols(), 7);
    // To the last bit, like forward(): the planner's inverse kinematics take the same steps as with KDL's solver.
    for (int row = 0; row < 3; ++row)
      for (int col = 0; col < 7; ++col)
        EXPECT_EQ(jacobian(row, col), expected(row, col))
            << "configuration " << i << ", (" << row << ", " << col << ")";
    expectSameBits(tip, chain.forward(q), i);
  }
  EXPECT_THROW(chain.tipJacobian(KDL::JntArray(3)), drum_description::ChainError);
}

TEST(StickChain, BrokenUrdfIsReportedByName)
{
  try
  {
    StickChain("<robot name='x'><link name='a'/><joint", "left", "broken.urdf");
    FAIL() << "no exception";
  }
  catch (const drum_description::ChainError& e)
  {
    EXPECT_NE(std::string(e.what()).find("broken.urdf"), std::string::npos) << e.what();
  }
}

TEST(StickChain, StickIsAboutFortyCentimetres)
{
  const StickChain chain(readFile(kDir + "/urdf/drummer.urdf"), "left");
  const KDL::Segment& last = chain.chain().segments.back();
  EXPECT_EQ(last.getName(), "left_stick_tip");
  EXPECT_NEAR(last.getFrameToTip().p.Norm(), 0.33, 0.02);  // grip to tip; the butt adds 0.07
}
