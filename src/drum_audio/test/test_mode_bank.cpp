#include "drum_audio/mode_bank.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

using drum_audio::ModeBank;
using drum_audio::v8f;

namespace
{

constexpr double kRate = 44100.0;

// Renders n samples of the bank (summing lanes) in pieces of the given sizes, striking at given samples.
struct Strikes
{
  std::size_t sample;
  std::vector<float> peaks;
};

std::vector<float> render(ModeBank& bank, std::size_t n, const std::vector<Strikes>& strikes,
                          const std::vector<std::size_t>& pieces)
{
  std::vector<float> out;
  std::size_t next = 0, piece = 0;
  alignas(32) v8f acc[512];
  while (out.size() < n)
  {
    const std::size_t pos = out.size();
    while (next < strikes.size() && strikes[next].sample == pos)
    {
      bank.strike(0, strikes[next].peaks.data(), strikes[next].peaks.size());
      ++next;
    }
    std::size_t len = std::min(
        { n - pos, pieces.empty() ? std::size_t{ 512 } : pieces[piece++ % pieces.size()], std::size_t{ 512 } });
    if (next < strikes.size())
      len = std::min(len, strikes[next].sample - pos);
    for (std::size_t i = 0; i < len; ++i)
      acc[i] = drum_audio::splat(0.0f);
    bank.render(len, acc);
    for (std::size_t i = 0; i < len; ++i)
      out.push_back(drum_audio::sumLanes(acc[i]));
  }
  return out;
}

double amplitudeNear(const std::vector<float>& x, std::size_t at, std::size_t width)
{
  double peak = 0.0;
  for (std::size_t i = at; i < at + width && i < x.size(); ++i)
    peak = std::max(peak, std::fabs(static_cast<double>(x[i])));
  return peak;
}

}  // namespace

TEST(ModeBank, AModeRingsAtItsFrequencyAndDecays60dBInItsT60)
{
  ModeBank bank;
  bank.beginVoice();
  ASSERT_TRUE(bank.addMode(441.0, 0.5, kRate));
  const auto out = render(bank, 44100, { { 0, { 1.0f } } }, {});
  // 441 Hz: a period of exactly 100 samples; count the upward zero crossings in a second.
  int crossings = 0;
  for (std::size_t i = 1; i < out.size(); ++i)
    crossings += out[i - 1] < 0.0f && out[i] >= 0.0f;
  EXPECT_NEAR(crossings, 441, 1);
  // The peak is the struck amplitude, and 0.5 s later it is 60 dB down.
  EXPECT_NEAR(amplitudeNear(out, 0, 100), 1.0, 0.01);
  EXPECT_NEAR(20.0 * std::log10(amplitudeNear(out, 22050, 100) / amplitudeNear(out, 0, 100)), -60.0, 0.5);
}

TEST(ModeBank, AStrikeSoundsFromItsOwnSampleOn)
{
  ModeBank bank;
  bank.beginVoice();
  bank.addMode(200.0, 0.3, kRate);
  bank.addMode(3000.0, 0.1, kRate);
  const auto out = render(bank, 2000, { { 1000, { 0.5f, 0.25f } } }, { 7, 300 });
  for (std::size_t i = 0; i < 1000; ++i)
    ASSERT_EQ(out[i], 0.0f) << i;
  // The first sample of a struck sine of peak p at w is p*sin(w), already non-zero.
  const double expected = 0.5 * std::sin(2 * M_PI * 200 / kRate) + 0.25 * std::sin(2 * M_PI * 3000 / kRate);
  EXPECT_NEAR(out[1000], expected, 1e-6);
  EXPECT_GT(out[1000], 0.0f);
}

TEST(ModeBank, ChunksOfAnySizeGiveTheSameBits)
{
  auto make = [] {
    ModeBank bank;
    // Two voices, 19 modes: several groups, batches of every size.
    bank.beginVoice();
    for (int k = 0; k < 11; ++k)
      bank.addMode(100.0 * (k + 1) * 1.13, 0.4 / (k + 1), kRate);
    bank.beginVoice();
    for (int k = 0; k < 8; ++k)
      bank.addMode(700.0 * (k + 1) * 1.07, 1.0, kRate);
    return bank;
  };
  std::vector<Strikes> strikes;
  std::vector<float> peaks(11, 0.3f);
  for (std::size_t s : { 0u, 5u, 333u, 334u, 2000u, 7777u })
    strikes.push_back({ s, peaks });
  ModeBank whole = make(), pieces = make(), ones = make();
  const auto a = render(whole, 12000, strikes, { 12000 });
  const auto b = render(pieces, 12000, strikes, { 441, 3, 1, 64, 1000, 17 });
  const auto c = render(ones, 3000, strikes, { 1 });
  ASSERT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0);
  ASSERT_EQ(std::memcmp(a.data(), c.data(), c.size() * sizeof(float)), 0);
}

TEST(ModeBank, HitsOnARingingDrumAddUpWithoutAJump)
{
  // Linear superposition: the response to two strikes is the sum of the responses to each (to float
  // rounding: the recurrences round differently, about -75 dB of the peak), and the second strike only
  // adds a rising sine (no step in the waveform).
  auto make = [] {
    ModeBank bank;
    bank.beginVoice();
    bank.addMode(185.0, 0.35, kRate);
    bank.addMode(295.0, 0.25, kRate);
    return bank;
  };
  ModeBank both = make(), first = make(), second = make();
  const std::vector<float> p = { 0.4f, 0.3f };
  const auto ab = render(both, 4000, { { 100, p }, { 1337, p } }, {});
  const auto a = render(first, 4000, { { 100, p } }, {});
  const auto b = render(second, 4000, { { 1337, p } }, {});
  double worst_step = 0.0;
  for (std::size_t i = 0; i < ab.size(); ++i)
  {
    EXPECT_NEAR(ab[i], a[i] + b[i], 2.5e-4) << i;
    if (i > 0)
      worst_step = std::max(worst_step, std::fabs(static_cast<double>(ab[i] - ab[i - 1])));
  }
  // A sine of peak 1.4 at 295 Hz moves at most 2*pi*295/44100*1.4 per sample.
  EXPECT_LT(worst_step, 2 * M_PI * 295 / kRate * 1.4);
}

TEST(ModeBank, HousekeepingSilencesDecayedModesExactly)
{
  ModeBank bank;
  bank.beginVoice();
  bank.addMode(1000.0, 0.05, kRate);
  const std::vector<float> p = { 1.0f };
  bank.strike(0, p.data(), 1);
  EXPECT_TRUE(bank.active());
  alignas(32) v8f acc[256];
  bool silent = false;
  for (int block = 0; block < 100 && !silent; ++block)
  {
    bank.render(256, acc);
    bank.housekeeping(1e-6f);
    silent = !bank.active();
  }
  ASSERT_TRUE(silent);
  for (auto& a : acc)
    a = drum_audio::splat(0.0f);
  bank.render(256, acc);
  for (const auto& a : acc)
    EXPECT_EQ(drum_audio::sumLanes(a), 0.0f);
}

TEST(ModeBank, LeavesOutModesThatWouldAlias)
{
  ModeBank bank;
  bank.beginVoice();
  EXPECT_TRUE(bank.addMode(20000.0, 1.0, kRate));
  EXPECT_FALSE(bank.addMode(21500.0, 1.0, kRate));
  EXPECT_FALSE(bank.addMode(0.0, 1.0, kRate));
  EXPECT_EQ(bank.slots(), 8u);
}
