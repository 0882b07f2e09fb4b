#include "drum_audio/modal_voice.h"

#include "drum_description/kit.h"
#include "spectrum.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using drum_audio::ModalVoice;
using drum_audio::ModeBank;
using drum_audio::NoiseBank;
using drum_audio::Strike;

namespace
{

constexpr double kRate = 44100.0;

const drum_description::Kit& kit()
{
  static const auto k = drum_description::Kit::fromFile(std::string(DRUM_DESCRIPTION_DIR) + "/config/kit.yaml");
  return k;
}

double shareAbove(const ModalVoice& voice, const Strike& s, double ratio)
{
  std::vector<float> p(voice.modes().size());
  voice.peaks(s, p.data());
  double high = 0.0, total = 0.0;
  for (std::size_t k = 0; k < p.size(); ++k)
  {
    total += p[k] * p[k];
    if (voice.modes()[k].ratio > ratio)
      high += p[k] * p[k];
  }
  return high / total;
}

}  // namespace

TEST(MembraneModes, AreTheIdealMembranesBesselZeros)
{
  const auto modes = drum_audio::membraneModes(8);
  ASSERT_EQ(modes.size(), 8u);
  // (m, n) and j_mn / j_01 of the ideal circular membrane, lowest first.
  const struct
  {
    int m, n;
    double ratio;
  } expected[] = { { 0, 1, 1.0 },    { 1, 1, 1.5933 }, { 2, 1, 2.1355 }, { 0, 2, 2.2954 },
                   { 3, 1, 2.6531 }, { 1, 2, 2.9173 }, { 4, 1, 3.1555 }, { 2, 2, 3.5001 } };
  for (std::size_t k = 0; k < 8; ++k)
  {
    EXPECT_EQ(modes[k].m, expected[k].m) << k;
    EXPECT_EQ(modes[k].n, expected[k].n) << k;
    EXPECT_NEAR(modes[k].ratio, expected[k].ratio, 2e-4) << k;
    EXPECT_NEAR(std::cyl_bessel_j(modes[k].m, modes[k].zero), 0.0, 1e-9) << k;
  }
  EXPECT_NEAR(modes[0].zero, 2.404825557695773, 1e-9);
}

TEST(ModalVoice, RingsAtTheKitsPitchTimesTheModeRatios)
{
  ModeBank bank;
  NoiseBank noise;
  const ModalVoice tom(kit().find("T2")->synth, kRate, bank, noise);
  const auto f = tom.frequencies();
  ASSERT_EQ(f.size(), ModalVoice::kModes);
  EXPECT_DOUBLE_EQ(f[0], 120.0);
  EXPECT_NEAR(f[1], 120.0 * 1.5933, 0.05);
  for (std::size_t k = 0; k < f.size(); ++k)
    EXPECT_DOUBLE_EQ(bank.frequency(k), f[k]);
}

TEST(ModalVoice, HarderStrikesAreLouderAndExciteMoreHighModes)
{
  ModeBank bank;
  NoiseBank noise;
  const ModalVoice snare(kit().find("SD")->synth, kRate, bank, noise);
  double last_share = 0.0;
  for (float hardness : { 0.2f, 0.5f, 0.8f, 1.0f })
  {
    const double share = shareAbove(snare, Strike{ 1.0f, hardness, 0.3f }, 2.0);
    EXPECT_GT(share, last_share) << hardness;
    last_share = share;
  }
  // Level scales every mode's peak.
  std::vector<float> a(ModalVoice::kModes), b(ModalVoice::kModes);
  snare.peaks(Strike{ 0.25f, 0.7f, 0.3f }, a.data());
  snare.peaks(Strike{ 0.5f, 0.7f, 0.3f }, b.data());
  for (std::size_t k = 0; k < a.size(); ++k)
    EXPECT_NEAR(b[k], 2.0f * a[k], 1e-6f);
}

TEST(ModalVoice, WhereTheHeadIsStruckShapesTheModes)
{
  ModeBank bank;
  NoiseBank noise;
  const ModalVoice tom(kit().find("T1")->synth, kRate, bank, noise);
  std::vector<float> centre(ModalVoice::kModes), off(ModalVoice::kModes);
  tom.peaks(Strike{ 1.0f, 1.0f, 0.0f }, centre.data());
  tom.peaks(Strike{ 1.0f, 1.0f, 0.5f }, off.data());
  // At the centre every mode with nodal diameters (m > 0) is at its floor; the (1,1) mode is strongest
  // halfway out, where J_1 peaks.
  ASSERT_EQ(tom.modes()[1].m, 1);
  EXPECT_LT(centre[1], 0.25f * centre[0]);
  EXPECT_GT(off[1] / off[0], 2.0f * centre[1] / centre[0]);
  // A full strike sums to a peak of 1 wherever it lands (the place sets the timbre, not the level).
  for (const auto* p : { &centre, &off })
  {
    double sum = 0.0;
    for (float v : *p)
      sum += v;
    EXPECT_NEAR(sum, 1.0, 1e-5);
  }
}

TEST(ModalVoice, EachTomsDominantFrequencyIsItsPitch)
{
  for (const char* code : { "T1", "T2" })
  {
    const auto& params = kit().find(code)->synth;
    ModeBank bank;
    NoiseBank noise;
    ModalVoice tom(params, kRate, bank, noise);
    tom.strike(Strike{ 0.5f, 0.7f, 0.0f });
    // 1.5 s of the modes, then the strongest bin of its spectrum (0.67 Hz bins), searched 40..2000 Hz.
    const std::size_t n = 1 << 16;
    std::vector<float> x;
    alignas(32) drum_audio::v8f acc[256];
    while (x.size() < n)
    {
      for (auto& a : acc)
        a = drum_audio::splat(0.0f);
      bank.render(256, acc);
      for (const auto& a : acc)
        x.push_back(drum_audio::sumLanes(a));
    }
    const double best_f = spectrum::dominant(spectrum::power(x, 0, n), kRate, 40.0, 2000.0);
    EXPECT_NEAR(best_f, params.pitch_hz, 0.02 * params.pitch_hz) << code;
    std::printf("[ measure  ] %s dominant frequency %.0f Hz, configured pitch %.0f Hz\n", code, best_f,
                params.pitch_hz);
  }
}
