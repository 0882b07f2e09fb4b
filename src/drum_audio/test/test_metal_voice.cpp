#include "drum_audio/metal_voice.h"

#include "drum_description/kit.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

using drum_audio::MetalVoice;
using drum_audio::ModeBank;
using drum_audio::NoiseBank;
using drum_audio::Strike;

namespace
{

constexpr double kRate = 44100.0;

const drum_description::SynthParams& params(const char* code)
{
  static const auto k = drum_description::Kit::fromFile(std::string(DRUM_DESCRIPTION_DIR) + "/config/kit.yaml");
  return k.find(code)->synth;
}

double meanT60(const std::vector<MetalVoice::Partial>& partials)
{
  double sum = 0.0;
  for (const auto& p : partials)
    sum += p.t60_s;
  return sum / partials.size();
}

}  // namespace

TEST(MetalVoice, PartialsAreInharmonicClusters)
{
  for (const char* code : { "HH", "CC", "RC" })
  {
    const auto partials = MetalVoice::partialsOf(params(code), kRate);
    ASSERT_GE(partials.size(), 20u) << code;
    // No partial (past the lowest) sits on a harmonic of the lowest: the spectrum is not a pitched tone.
    const double f0 = partials.front().frequency_hz;
    int harmonic = 0;
    for (std::size_t k = 1; k < partials.size(); ++k)
    {
      const double h = partials[k].frequency_hz / f0;
      harmonic += std::fabs(h - std::round(h)) < 0.005;
    }
    EXPECT_LE(harmonic, 2) << code;
    // Clusters: most partials have a neighbour within 3 %, which beats against them (the shimmer).
    int clustered = 0;
    for (std::size_t k = 0; k < partials.size(); ++k)
      for (std::size_t j = 0; j < partials.size(); ++j)
        if (j != k && std::fabs(partials[j].frequency_hz / partials[k].frequency_hz - 1.0) < 0.03)
        {
          ++clustered;
          break;
        }
    EXPECT_GE(clustered, static_cast<int>(partials.size()) - 2) << code;
    for (const auto& p : partials)
      EXPECT_LT(p.frequency_hz, 0.48 * kRate);
  }
}

TEST(MetalVoice, TheHiHatIsShortTheCrashLongAndBright)
{
  const auto hh = MetalVoice::partialsOf(params("HH"), kRate);
  const auto cc = MetalVoice::partialsOf(params("CC"), kRate);
  EXPECT_GT(meanT60(cc), 8.0 * meanT60(hh));
  for (const auto& p : hh)
    EXPECT_LT(p.t60_s, 0.15);
  // The crash's highs ring nearly as long as its lows.
  EXPECT_GT(cc.back().t60_s, 0.5 * cc.front().t60_s);
  // Its strongest partials lie in the kHz.
  const auto strongest =
      std::max_element(cc.begin(), cc.end(), [](const auto& a, const auto& b) { return a.weight < b.weight; });
  EXPECT_GT(strongest->frequency_hz, 2000.0);
}

TEST(MetalVoice, TheRideHasAClearPing)
{
  ModeBank bank;
  NoiseBank noise;
  const MetalVoice ride(params("RC"), kRate, bank, noise);
  std::vector<float> p(ride.partials().size());
  ride.peaks(Strike{ 1.0f, 0.8f, 0.2f }, p.data());
  // The strongest partial is the ping at the pitch, far above any of the wash, and it rings the longest.
  const auto top = std::max_element(p.begin(), p.end()) - p.begin();
  EXPECT_TRUE(ride.partials()[top].ping);
  EXPECT_DOUBLE_EQ(ride.partials()[top].frequency_hz, params("RC").pitch_hz);
  float wash = 0.0f;
  for (std::size_t k = 0; k < p.size(); ++k)
    if (!ride.partials()[k].ping)
      wash = std::max(wash, p[k]);
  EXPECT_GT(p[top], 2.0f * wash);
  EXPECT_DOUBLE_EQ(ride.partials()[top].t60_s, params("RC").decay_s);
}

TEST(MetalVoice, HarderStrikesExciteMoreHighPartials)
{
  ModeBank bank;
  NoiseBank noise;
  const MetalVoice crash(params("CC"), kRate, bank, noise);
  double last = 0.0;
  for (float hardness : { 0.2f, 0.5f, 0.8f, 1.0f })
  {
    std::vector<float> p(crash.partials().size());
    crash.peaks(Strike{ 1.0f, hardness, 0.5f }, p.data());
    double high = 0.0, total = 0.0;
    for (std::size_t k = 0; k < p.size(); ++k)
    {
      total += p[k] * p[k];
      if (crash.partials()[k].frequency_hz > 4000.0)
        high += p[k] * p[k];
    }
    EXPECT_GT(high / total, last) << hardness;
    last = high / total;
  }
}
