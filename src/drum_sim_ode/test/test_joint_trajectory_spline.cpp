// Hermite interpolation of joint trajectories and the reasons a trajectory is refused (the segments
// themselves: drum_description/test/test_quintic.cpp).
#include "drum_sim_ode/joint_trajectory_spline.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace drum_sim_ode;

namespace
{

const std::vector<JointBounds> kBounds = { { "a", -1.0, 1.0 }, { "b", -2.0, 2.0 } };

TrajectoryPoint point(double t, std::vector<double> q, std::vector<double> v = {}, std::vector<double> a = {})
{
  TrajectoryPoint p;
  p.time_from_start_ns = std::llround(t * 1e9);
  p.positions = std::move(q);
  p.velocities = std::move(v);
  p.accelerations = std::move(a);
  return p;
}

JointTrajectory twoJoints(std::vector<TrajectoryPoint> points)
{
  return { { "a", "b" }, std::move(points) };
}

std::string refusal(const JointTrajectory& t)
{
  try
  {
    validateTrajectory(t, kBounds);
  }
  catch (const TrajectoryError& e)
  {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(JointTrajectorySpline, QuinticThroughEveryPointAndSmoothAtKnots)
{
  const JointTrajectory t = twoJoints({ point(0.5, { 0.3, -0.2 }, { 0.5, 0.0 }, { 0.0, 1.0 }),
                                        point(1.0, { -0.1, 0.4 }, { 0.0, -0.3 }, { -2.0, 0.0 }),
                                        point(1.25, { 0.2, 0.1 }, { 0.0, 0.0 }, { 0.0, 0.0 }) });
  ASSERT_EQ(refusal(t), "");
  const JointTrajectorySpline spline(t, { 0.05, 0.0 });
  EXPECT_EQ(spline.interpolation(), Interpolation::Quintic);
  EXPECT_EQ(spline.durationNs(), 1250000000);
  double q[2], qd[2], qdd[2];
  spline.sample(0, q, qd, qdd);  // starts from the held positions, at rest
  EXPECT_DOUBLE_EQ(q[0], 0.05);
  EXPECT_DOUBLE_EQ(qd[0], 0.0);
  for (const TrajectoryPoint& p : t.points)
  {
    spline.sample(p.time_from_start_ns, q, qd, qdd);
    for (int j = 0; j < 2; ++j)
    {
      EXPECT_NEAR(q[j], p.positions[j], 1e-12);
      EXPECT_NEAR(qd[j], p.velocities[j], 1e-9);
      EXPECT_NEAR(qdd[j], p.accelerations[j], 1e-6);
    }
    // Either side of the knot: position, velocity and acceleration continuous.
    double q1[2], qd1[2], qdd1[2];
    spline.sample(p.time_from_start_ns - 1000, q, qd, qdd);
    spline.sample(p.time_from_start_ns + 1000, q1, qd1, qdd1);
    if (p.time_from_start_ns < spline.durationNs())
      for (int j = 0; j < 2; ++j)
      {
        EXPECT_NEAR(q[j], q1[j], 1e-5);
        EXPECT_NEAR(qd[j], qd1[j], 1e-3);
        EXPECT_NEAR(qdd[j], qdd1[j], 0.5);
      }
  }
  spline.sample(5000000000, q, qd, qdd);  // after the end: the last point, at rest
  EXPECT_DOUBLE_EQ(q[1], 0.1);
  EXPECT_DOUBLE_EQ(qd[1], 0.0);
}

TEST(JointTrajectorySpline, CubicWithVelocitiesLinearWithout)
{
  const JointTrajectorySpline cubic(twoJoints({ point(1.0, { 0.5, 0.5 }, { 0.0, 0.0 }) }), { 0.0, 0.0 });
  EXPECT_EQ(cubic.interpolation(), Interpolation::Cubic);
  double q[2], qd[2], qdd[2];
  cubic.sample(500000000, q, qd, qdd);
  EXPECT_NEAR(q[0], 0.25, 1e-12);  // symmetric rest-to-rest cubic is halfway at half time
  const JointTrajectorySpline linear(twoJoints({ point(1.0, { 0.5, -0.5 }) }), { 0.0, 0.0 });
  EXPECT_EQ(linear.interpolation(), Interpolation::Linear);
  linear.sample(250000000, q, qd, qdd);
  EXPECT_NEAR(q[0], 0.125, 1e-12);
  EXPECT_NEAR(qd[1], -0.5, 1e-12);
}

TEST(JointTrajectorySpline, FirstPointAtZeroStartsThere)
{
  const JointTrajectorySpline s(twoJoints({ point(0.0, { 0.5, 0.5 }), point(1.0, { 0.0, 0.0 }) }), { 0.0, 0.0 });
  double q[2], qd[2], qdd[2];
  s.sample(0, q, qd, qdd);
  EXPECT_DOUBLE_EQ(q[0], 0.5);
  s.sample(-1, q, qd, qdd);
  EXPECT_DOUBLE_EQ(q[0], 0.5);
}

TEST(ValidateTrajectory, RefusesWithAReason)
{
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(refusal(twoJoints({ point(0.1, { 0.0, 0.0 }) })), "");
  EXPECT_NE(refusal({ { "a", "c" }, { point(0.1, { 0.0, 0.0 }) } }).find("unknown joint 'c'"), std::string::npos);
  EXPECT_NE(refusal({ { "a", "a" }, { point(0.1, { 0.0, 0.0 }) } }).find("named twice"), std::string::npos);
  EXPECT_NE(refusal(twoJoints({ point(0.1, { nan, 0.0 }) })).find("NaN"), std::string::npos);
  EXPECT_NE(refusal(twoJoints({ point(0.1, { 0.0, 0.0 }, { 0.0, nan }) })).find("NaN"), std::string::npos);
  EXPECT_NE(refusal(twoJoints({ point(0.2, { 0.0, 0.0 }), point(0.2, { 0.1, 0.0 }) })).find("does not increase"),
            std::string::npos);
  EXPECT_NE(refusal(twoJoints({ point(0.2, { 0.0, 0.0 }), point(0.1, { 0.1, 0.0 }) })).find("does not increase"),
            std::string::npos);
  EXPECT_NE(refusal(twoJoints({ point(-0.1, { 0.0, 0.0 }) })).find("negative"), std::string::npos);
  EXPECT_NE(refusal(twoJoints({ point(0.1, { 1.5, 0.0 }) })).find("outside the joint limits"), std::string::npos);
  EXPECT_NE(refusal(twoJoints({ point(0.1, { 0.0 }) })).find("1 positions for 2 joints"), std::string::npos);
  EXPECT_NE(refusal(twoJoints({ point(0.1, { 0.0, 0.0 }, { 0.0, 0.0 }), point(0.2, { 0.0, 0.0 }) })).find("velocities"),
            std::string::npos);
  EXPECT_NE(refusal(twoJoints({ point(0.1, { 0.0, 0.0 }, {}, { 0.0, 0.0 }) })).find("accelerations"),
            std::string::npos);
  EXPECT_NE(refusal(twoJoints({})).find("no points"), std::string::npos);
  EXPECT_NE(refusal({ {}, { point(0.1, {}) } }).find("no joints"), std::string::npos);
}
