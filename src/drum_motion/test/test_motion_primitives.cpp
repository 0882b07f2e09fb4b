// The committed motion primitives (config/primitives.yaml), checked by forward kinematics, and the
// checks that catch primitives that no longer fit the robot or the kit.
#include "fixtures.h"

#include "drum_description/description.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

using namespace drum_motion;
using test_fixtures::model;
using test_fixtures::primitives;
using test_fixtures::readFile;

namespace
{
std::string errorOf(const MotionPrimitives& p, const DrummerModel& m)
{
  try
  {
    p.verify(m);
  }
  catch (const PrimitivesError& e)
  {
    return e.what();
  }
  return "(no error)";
}
}  // namespace

TEST(MotionPrimitives, EveryDrumHasAPrimitiveThatPassesItsCheck)
{
  EXPECT_EQ(primitives().all().size(), model()->kit().drums().size());
  EXPECT_NO_THROW(primitives().verify(*model()));
}

TEST(MotionPrimitives, ForwardKinematicsPutsTheTipOnTheSurfaceAndStraightAbove)
{
  for (const auto& drum : model()->kit().drums())
  {
    const MotionPrimitive& p = primitives().of(drum.code);
    const Arm& arm = model()->arm(drum.stick);
    EXPECT_EQ(p.stick, drum.stick);
    const KDL::Frame to_drum = model()->drumFrame(drum).Inverse();
    const KDL::Frame contact = arm.tipFrame(p.contact);
    const KDL::Vector local = to_drum * contact.p;
    // The tip sphere rests on the playing surface, well inside the rim.
    EXPECT_NEAR(local.z(), arm.tipRadius(), 1e-6) << drum.code;
    EXPECT_LT(std::hypot(local.x(), local.y()), drum.radius - 0.04) << drum.code;
    // The stick points down at the surface, at least the generator's min_tilt (to the last correction onto the point).
    EXPECT_LT((to_drum.M * contact.M.UnitX()).z(), -std::sin(MotionPrimitives::Options{}.min_tilt) + 1e-3) << drum.code;
    EXPECT_GE(arm.chain().limitClearance(p.contact), 0.2) << drum.code;
    double previous = 0.0;
    for (drum_tabs::Mark mark : kMarks)
    {
      const KDL::Vector start = to_drum * arm.tipFrame(p.startPose(mark)).p;
      const double h = p.strike_height[indexOf(mark)];
      EXPECT_NEAR(start.x(), local.x(), 1e-6) << drum.code << " " << drum_tabs::nameOf(mark);
      EXPECT_NEAR(start.y(), local.y(), 1e-6) << drum.code << " " << drum_tabs::nameOf(mark);
      EXPECT_NEAR(start.z(), local.z() + h, 1e-6) << drum.code << " " << drum_tabs::nameOf(mark);
      EXPECT_GT(h, previous) << drum.code << ": accents start higher than normal hits, normal than ghosts";
      previous = h;
      EXPECT_GE(arm.chain().limitClearance(p.startPose(mark)), 0.2) << drum.code << " " << drum_tabs::nameOf(mark);
    }
  }
}

TEST(MotionPrimitives, YamlRoundTripKeepsEveryPose)
{
  const MotionPrimitives again = MotionPrimitives::fromYaml(primitives().toYaml(), "round trip");
  for (const auto& [code, p] : primitives().all())
  {
    const MotionPrimitive& q = again.of(code);
    EXPECT_EQ(q.stick, p.stick);
    EXPECT_LT((q.contact.data - p.contact.data).cwiseAbs().maxCoeff(), 1e-9) << code;
    for (drum_tabs::Mark mark : kMarks)
      EXPECT_LT((q.startPose(mark).data - p.startPose(mark).data).cwiseAbs().maxCoeff(), 1e-9) << code;
  }
}

TEST(MotionPrimitives, AMovedDrumIsNamed)
{
  std::string kit = readFile(test_fixtures::descriptionFile("config/kit.yaml"));
  const std::string from = "position: [0.60, -0.18, -0.18]";  // the snare
  ASSERT_NE(kit.find(from), std::string::npos);
  kit.replace(kit.find(from), from.size(), "position: [0.60, -0.18, -0.16]");
  const DrummerModel moved(
      readFile(test_fixtures::descriptionFile("urdf/drummer.urdf")), "drummer.urdf",
      drum_description::Kit::fromString(kit, "kit.yaml"),
      drum_description::readReadyPoseFile(test_fixtures::descriptionFile("config/ready_pose.yaml")),
      drum_description::readAccelerationLimitsFile(test_fixtures::descriptionFile("config/joint_limits.yaml")));
  const std::string error = errorOf(primitives(), moved);
  EXPECT_NE(error.find("SD: the contact point"), std::string::npos) << error;
  EXPECT_NE(error.find("make_primitives"), std::string::npos) << error;
}

TEST(MotionPrimitives, AMissingDrumIsNamed)
{
  std::string text = primitives().toYaml();
  const auto at = text.find("  T2:");
  ASSERT_NE(at, std::string::npos);
  text.erase(at);  // T2 is last in the file
  const std::string error = errorOf(MotionPrimitives::fromYaml(text, "short.yaml"), *model());
  EXPECT_EQ(error.rfind("short.yaml: no primitive for drum T2", 0), 0u) << error;
}

TEST(MotionPrimitives, BrokenYamlIsNamed)
{
  try
  {
    MotionPrimitives::fromYaml("drums:\n  SD: {stick: right, contact: [1, 2}\n", "bad.yaml");
    FAIL() << "no error";
  }
  catch (const PrimitivesError& e)
  {
    EXPECT_EQ(std::string(e.what()).rfind("bad.yaml:", 0), 0u) << e.what();
  }
}

TEST(MotionPrimitives, AlongLineMovesTheTipStraight)
{
  const MotionPrimitive& p = primitives().of("HH");
  const Arm& arm = model()->arm("left");
  const KDL::Vector direction(0.3, -0.2, 0.5);
  const KDL::JntArray q = MotionPrimitives::alongLine(arm, p.contact, direction, 0.08);
  KDL::Vector unit = direction;
  unit.Normalize();
  EXPECT_LT(length(arm.tipFrame(q).p - (p.contact_point + unit * 0.08)), 1e-9);
}

TEST(MotionPrimitives, TheReadyPoseIsTheOneAmongThesePrimitives)
{
  // drum_description's ready pose was written from these primitives (make_primitives --ready-out).
  const auto ready = primitives().readyPose(*model());
  for (const Arm* arm : { &model()->left(), &model()->right() })
    for (unsigned int i = 0; i < arm->size(); ++i)
      EXPECT_NEAR(arm->ready()(i), ready.at(arm->limits()[i].name), 1e-4) << arm->limits()[i].name;
}
