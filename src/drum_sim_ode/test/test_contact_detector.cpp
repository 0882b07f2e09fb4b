// Strike onsets found geometrically from tip positions sampled at the physics steps.
#include "drum_sim_ode/contact_detector.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

using drum_sim_ode::ContactDetector;
using drum_sim_ode::DrumHit;

namespace
{
constexpr int64_t kStep = 1000000;  // 1 ms
constexpr double kTip = 0.009;
constexpr double kRadius = 0.15;
const KDL::Frame kDrum(KDL::Vector(0.6, -0.18, -0.18));

ContactDetector detector()
{
  return ContactDetector({ { "SD", kDrum, kRadius } }, { { "left", kTip }, { "right", kTip } }, 0.005);
}

// Runs the right tip along path(t) (the left one far away), sampled every step, and returns the hits.
std::vector<DrumHit> run(const std::function<KDL::Vector(double)>& path, double duration, int64_t t0 = 0)
{
  ContactDetector d = detector();
  const KDL::Vector away(0, 1, 1);
  d.reset({ away, path(0.0) }, t0);
  std::vector<DrumHit> hits;
  for (int64_t k = 1; k * kStep <= std::llround(duration * 1e9); ++k)
    d.update({ away, path(k * kStep * 1e-9) }, t0 + k * kStep, hits);
  return hits;
}
}  // namespace

TEST(ContactDetector, DroppedTipGivesOneHitAtTheAnalyticCrossing)
{
  // Dropped from 8 cm above the surface at 0.5 m/s, under gravity, 3 cm off the centre.
  const double g = 9.81, v0 = 0.5, h0 = 0.08;
  auto path = [&](double t) { return kDrum * KDL::Vector(0.03, -0.01, kTip + h0 - v0 * t - 0.5 * g * t * t); };
  const double crossing = (-v0 + std::sqrt(v0 * v0 + 2 * g * h0)) / g;  // the sphere's bottom reaches z = 0
  const std::vector<DrumHit> hits = run(path, 0.2, 5000000000);
  ASSERT_EQ(hits.size(), 1u);                                  // it keeps falling through the plane: still one
  EXPECT_NEAR(hits[0].stamp_ns * 1e-9, 5.0 + crossing, 1e-4);  // the bar: 0.1 ms
  EXPECT_NEAR(hits[0].stamp_ns * 1e-9, 5.0 + crossing, 2e-6);  // what linear interpolation gives
  EXPECT_NEAR(hits[0].speed, v0 + g * crossing, 0.01);
  EXPECT_NEAR(hits[0].position.x(), 0.03, 1e-9);
  EXPECT_NEAR(hits[0].position.y(), -0.01, 1e-9);
  EXPECT_DOUBLE_EQ(hits[0].position.z(), 0.0);
  EXPECT_EQ(hits[0].drum, "SD");
  EXPECT_EQ(hits[0].stick, "right");
}

TEST(ContactDetector, ReboundsAndRestingGiveOneHitPerStroke)
{
  // Down at 1 m/s, a 3 mm rebound, down again, rattling at 0.1 mm on the surface, then a 2 cm lift and a
  // second stroke: two hits.
  auto height = [](double t) {
    if (t < 0.051)
      return 0.0505 - t;  // reaches the surface at 50.5 ms, 0.5 mm into it at the next step
    if (t < 0.071)
      return -0.0005 + 0.0035 * std::sin(M_PI * (t - 0.051) / 0.02);  // rebound
    if (t < 0.2)
      return 1e-4 * std::sin(2 * M_PI * t / 0.004);  // resting, rattling
    if (t < 0.3)
      return 0.2 * (t - 0.2);       // lift to 2 cm
    return 0.02 - 0.5 * (t - 0.3);  // second stroke at 340 ms
  };
  const std::vector<DrumHit> hits = run([&](double t) { return kDrum * KDL::Vector(0, 0, kTip + height(t)); }, 0.4);
  ASSERT_EQ(hits.size(), 2u);
  EXPECT_NEAR(hits[0].stamp_ns * 1e-9, 0.0505, 1e-6);
  EXPECT_NEAR(hits[0].speed, 1.0, 1e-6);
  EXPECT_NEAR(hits[1].stamp_ns * 1e-9, 0.34, 1e-6);
  EXPECT_NEAR(hits[1].speed, 0.5, 1e-6);
}

TEST(ContactDetector, NearMissGivesNoHit)
{
  // Straight down just outside the surface: the sphere's centre passes 1 mm beyond the radius.
  auto beside = [](double t) { return kDrum * KDL::Vector(kRadius + 0.001, 0, kTip + 0.05 - t); };
  EXPECT_TRUE(run(beside, 0.2).empty());
  // Down beside the drum, then in under it: a tip coming from below the surface never strikes.
  auto under = [](double t) {
    const double x = t < 0.1 ? kRadius + 0.02 : kRadius + 0.02 - (t - 0.1) * 1.0;
    return kDrum * KDL::Vector(x, 0, kTip + 0.05 - std::min(t, 0.1) * 1.0);
  };
  EXPECT_TRUE(run(under, 0.2).empty());
}

TEST(ContactDetector, ContactPointIsInTheDrumFrame)
{
  // A tilted drum: the strike is found along its own normal, the point reported in its own frame.
  const KDL::Frame tilted(KDL::Rotation::RPY(0.3, 0.0, 0.5), KDL::Vector(0.8, 0.5, 0.0));
  ContactDetector d({ { "CC", tilted, 0.16 } }, { { "left", kTip } }, 0.005);
  auto path = [&](double t) { return tilted * KDL::Vector(-0.04, 0.02, kTip + 0.03 - 0.6 * t); };
  d.reset({ path(0) }, 0);
  std::vector<DrumHit> hits;
  for (int k = 1; k <= 100; ++k)
    d.update({ path(k * 1e-3) }, k * kStep, hits);
  ASSERT_EQ(hits.size(), 1u);
  EXPECT_EQ(hits[0].stick, "left");
  EXPECT_NEAR(hits[0].stamp_ns * 1e-9, 0.05, 1e-6);
  EXPECT_NEAR(hits[0].position.x(), -0.04, 1e-9);
  EXPECT_NEAR(hits[0].position.y(), 0.02, 1e-9);
  EXPECT_NEAR(hits[0].speed, 0.6, 1e-6);
}
