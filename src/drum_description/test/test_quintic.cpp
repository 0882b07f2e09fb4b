// QuinticSegment: the boundary states it was asked for (quintic, cubic and linear), smoothness, and exact
// extremes. The planner plans with these segments and the simulator interpolates with them: tested here once.
#include "drum_description/quintic.h"

#include <gtest/gtest.h>

#include <cmath>

using drum_description::JointState1;
using drum_description::QuinticSegment;

TEST(QuinticSegment, MeetsBothBoundaryStates)
{
  const JointState1 a{ 0.3, -1.2, 4.0 }, b{ -0.7, 0.5, -2.5 };
  const QuinticSegment s(0.37, a, b);
  EXPECT_NEAR(s.position(0.0), a.q, 1e-12);
  EXPECT_NEAR(s.velocity(0.0), a.qd, 1e-12);
  EXPECT_NEAR(s.acceleration(0.0), a.qdd, 1e-12);
  EXPECT_NEAR(s.position(0.37), b.q, 1e-9);
  EXPECT_NEAR(s.velocity(0.37), b.qd, 1e-9);
  EXPECT_NEAR(s.acceleration(0.37), b.qdd, 1e-8);
}

TEST(QuinticSegment, MeetsBothBoundaryStatesOverAShortSegment)
{
  const QuinticSegment s(0.25, { 0.1, -0.4, 2.0 }, { 0.7, 0.3, -1.5 });
  EXPECT_NEAR(s.position(0.0), 0.1, 1e-12);
  EXPECT_NEAR(s.velocity(0.0), -0.4, 1e-12);
  EXPECT_NEAR(s.acceleration(0.0), 2.0, 1e-12);
  EXPECT_NEAR(s.position(0.25), 0.7, 1e-12);
  EXPECT_NEAR(s.velocity(0.25), 0.3, 1e-10);
  EXPECT_NEAR(s.acceleration(0.25), -1.5, 1e-9);
}

TEST(QuinticSegment, CubicMeetsBothEndsPositionsAndVelocities)
{
  const QuinticSegment s = QuinticSegment::cubic(0.5, -0.2, 1.0, 0.4, -0.5);
  EXPECT_NEAR(s.position(0.0), -0.2, 1e-12);
  EXPECT_NEAR(s.velocity(0.0), 1.0, 1e-12);
  EXPECT_NEAR(s.position(0.5), 0.4, 1e-12);
  EXPECT_NEAR(s.velocity(0.5), -0.5, 1e-12);
  EXPECT_EQ(s.coefficients()[4], 0.0);
  EXPECT_EQ(s.coefficients()[5], 0.0);
}

TEST(QuinticSegment, LinearIsAStraightLine)
{
  const QuinticSegment s = QuinticSegment::linear(2.0, 0.5, -0.5);
  EXPECT_NEAR(s.position(0.5), 0.25, 1e-12);
  EXPECT_NEAR(s.velocity(1.3), -0.5, 1e-12);
  EXPECT_EQ(s.acceleration(1.3), 0.0);
}

TEST(QuinticSegment, DerivativesAgreeWithFiniteDifferences)
{
  const QuinticSegment s(0.8, { 1.0, 0.2, -3.0 }, { 1.5, -0.4, 1.0 });
  const double h = 1e-6;
  for (double t = 0.05; t < 0.8; t += 0.1)
  {
    EXPECT_NEAR(s.velocity(t), (s.position(t + h) - s.position(t - h)) / (2 * h), 1e-6);
    EXPECT_NEAR(s.acceleration(t), (s.velocity(t + h) - s.velocity(t - h)) / (2 * h), 1e-5);
    EXPECT_NEAR(s.jerk(t), (s.acceleration(t + h) - s.acceleration(t - h)) / (2 * h), 1e-3);
  }
}

TEST(QuinticSegment, RestToRestHasTheTextbookPeaks)
{
  // From rest to rest over d in T: peak velocity 15 d / 8 T, peak acceleration 10 d / (sqrt(3) T^2).
  const double d = 0.6, T = 0.5;
  const QuinticSegment s(T, { 0.0, 0.0, 0.0 }, { d, 0.0, 0.0 });
  EXPECT_NEAR(s.maxAbsVelocity(), 15.0 * d / (8.0 * T), 1e-9);
  EXPECT_NEAR(s.maxAbsAcceleration(), 10.0 * d / (std::sqrt(3.0) * T * T), 1e-9);
  EXPECT_NEAR(s.minPosition(), 0.0, 1e-12);
  EXPECT_NEAR(s.maxPosition(), d, 1e-12);
}

TEST(QuinticSegment, ExtremesMatchDenseSampling)
{
  const QuinticSegment s(0.45, { 0.1, 2.5, -30.0 }, { 0.0, -1.5, 25.0 });
  double v = 0.0, a = 0.0, lo = INFINITY, hi = -INFINITY;
  for (int i = 0; i <= 200000; ++i)
  {
    const double t = 0.45 * i / 200000;
    v = std::max(v, std::abs(s.velocity(t)));
    a = std::max(a, std::abs(s.acceleration(t)));
    lo = std::min(lo, s.position(t));
    hi = std::max(hi, s.position(t));
  }
  EXPECT_NEAR(s.maxAbsVelocity(), v, 1e-8);
  EXPECT_NEAR(s.maxAbsAcceleration(), a, 1e-6);
  EXPECT_NEAR(s.minPosition(), lo, 1e-10);
  EXPECT_NEAR(s.maxPosition(), hi, 1e-10);
  EXPECT_GE(s.maxAbsVelocity(), v);  // never below what sampling finds
}

TEST(QuinticSegment, OnePassExtremesEqualTheSeparateSearches)
{
  for (const QuinticSegment& s : { QuinticSegment(0.45, { 0.1, 2.5, -30.0 }, { 0.0, -1.5, 25.0 }),
                                   QuinticSegment(1.2, { -0.4, 0.0, 0.0 }, { 0.9, 0.3, -4.0 }),
                                   QuinticSegment(0.05, { 0.0, -1.0, 80.0 }, { 0.0, 1.0, -80.0 }) })
  {
    const QuinticSegment::Extremes x = s.extremes();
    EXPECT_EQ(x.min_position, s.minPosition());
    EXPECT_EQ(x.max_position, s.maxPosition());
    EXPECT_EQ(x.max_abs_velocity, s.maxAbsVelocity());
    EXPECT_EQ(x.max_abs_acceleration, s.maxAbsAcceleration());
  }
}

TEST(QuinticSegment, EqualRestStatesHold)
{
  const QuinticSegment s(2.0, { 0.4, 0.0, 0.0 }, { 0.4, 0.0, 0.0 });
  for (double t = 0.0; t <= 2.0; t += 0.25)
    EXPECT_DOUBLE_EQ(s.position(t), 0.4);
  EXPECT_EQ(s.maxAbsVelocity(), 0.0);
}

TEST(QuinticSegment, RejectsAnEmptyDuration)
{
  EXPECT_THROW(QuinticSegment(0.0, {}, {}), std::invalid_argument);
  EXPECT_THROW(QuinticSegment(-1.0, {}, {}), std::invalid_argument);
  EXPECT_THROW(QuinticSegment::cubic(0.0, 0.0, 0.0, 1.0, 0.0), std::invalid_argument);
  EXPECT_THROW(QuinticSegment::linear(-1.0, 0.0, 1.0), std::invalid_argument);
}
