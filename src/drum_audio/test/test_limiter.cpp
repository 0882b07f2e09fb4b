#include "drum_audio/limiter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using drum_audio::Limiter;

TEST(Limiter, LeavesEverythingBelowTheThresholdUntouched)
{
  Limiter limiter(0.9f, 0.05, 44100.0);
  for (int i = 0; i < 10000; ++i)
  {
    const float x = 0.89f * std::sin(0.01f * i);
    ASSERT_EQ(limiter.process(x), x);
  }
  EXPECT_EQ(limiter.stats().limited, 0u);
  EXPECT_TRUE(limiter.idle());
}

TEST(Limiter, NeverLetsAPeakThroughAndRecovers)
{
  Limiter limiter(0.98f, 0.05, 44100.0);
  float loudest = 0.0f;
  for (int i = 0; i < 4410; ++i)
  {
    const float x = 25.0f * std::sin(0.05f * i) * (i % 3 == 0 ? 1.0f : -0.7f);
    loudest = std::max(loudest, std::fabs(limiter.process(x)));
  }
  EXPECT_LE(loudest, 0.98f);
  EXPECT_GT(loudest, 0.9f);
  EXPECT_NEAR(limiter.stats().peak_in, 25.0f, 0.1f);
  EXPECT_LT(limiter.stats().min_gain, 0.05f);
  // After the loud part, the gain comes back up: half a second later a quiet signal passes unchanged.
  for (int i = 0; i < 22050; ++i)
    limiter.process(0.1f * std::sin(0.05f * i));
  EXPECT_EQ(limiter.process(0.5f), 0.5f);
}

TEST(Limiter, AttacksInstantlySoAnOnsetIsNotMoved)
{
  Limiter limiter(0.5f, 0.05, 44100.0);
  EXPECT_EQ(limiter.process(0.0f), 0.0f);
  const float y = limiter.process(2.0f);  // the loud onset itself is already at the threshold
  EXPECT_FLOAT_EQ(y, 0.5f);
  EXPECT_GT(limiter.process(1e-3f), 0.0f);  // never turns a non-zero sample into zero
}
