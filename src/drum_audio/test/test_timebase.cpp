#include "drum_audio/timebase.h"

#include <gtest/gtest.h>

using drum_audio::nanosAtSample;
using drum_audio::sampleAtNanos;

TEST(Timebase, RoundsToTheNearestSample)
{
  EXPECT_EQ(sampleAtNanos(0, 44100), 0u);
  EXPECT_EQ(sampleAtNanos(1000000000, 44100), 44100u);
  EXPECT_EQ(sampleAtNanos(10000000, 44100), 441u);  // a 10 ms window
  // 1/44100 s = 22675.73 ns: just under half a sample rounds down, half a sample and more rounds up.
  EXPECT_EQ(sampleAtNanos(11337, 44100), 0u);
  EXPECT_EQ(sampleAtNanos(11338, 44100), 1u);
  EXPECT_EQ(sampleAtNanos(1500000000, 2), 3u);
  EXPECT_EQ(sampleAtNanos(250000000, 2), 1u);  // exactly half: up
}

TEST(Timebase, HoldsForLongRunsWithoutOverflow)
{
  // A year of sim time: ns * rate overflows 64 bits; the 128-bit product does not.
  const std::uint64_t year_ns = 365ull * 24 * 3600 * 1000000000ull;
  EXPECT_EQ(sampleAtNanos(year_ns, 44100), 365ull * 24 * 3600 * 44100);
  EXPECT_EQ(sampleAtNanos(year_ns, 192000), 365ull * 24 * 3600 * 192000);
}

TEST(Timebase, TheStampOfASampleMapsBackToIt)
{
  for (std::uint64_t s : { 0ull, 1ull, 2ull, 440ull, 441ull, 44099ull, 44100ull, 123456789ull, 9876543210ull })
  {
    EXPECT_EQ(sampleAtNanos(nanosAtSample(s, 44100), 44100), s) << s;
    EXPECT_EQ(sampleAtNanos(nanosAtSample(s, 48000), 48000), s) << s;
  }
  EXPECT_EQ(nanosAtSample(441, 44100), 10000000u);
  EXPECT_EQ(nanosAtSample(1, 44100), 22676u);  // 22675.74 rounded
}

TEST(Timebase, WindowsThatTileGiveChunksThatTile)
{
  // Consecutive 10 ms windows: each chunk starts where the previous one ended, with no float drift.
  std::uint64_t expected = 0, total = 0;
  for (std::uint64_t k = 0; k < 100000; ++k)
  {
    const std::uint64_t start = sampleAtNanos(k * 10000000ull, 44100);
    const std::uint64_t end = sampleAtNanos((k + 1) * 10000000ull, 44100);
    ASSERT_EQ(start, expected);
    expected = end;
    total += end - start;
  }
  EXPECT_EQ(total, 1000ull * 44100);
}
