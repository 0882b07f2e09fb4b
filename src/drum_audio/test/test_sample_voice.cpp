#include "drum_audio/drum_synth.h"
#include "drum_audio/sample_voice.h"
#include "drum_audio/wav_io.h"
#include "tmp_dir.h"

#include <gtest/gtest.h>

#include <cmath>

using drum_audio::DrumSynth;
using drum_audio::SampleVoice;
using drum_audio::SynthConfig;
using drum_audio::SynthError;

namespace
{

std::vector<float> clip(std::size_t n)
{
  std::vector<float> x(n);
  for (std::size_t i = 0; i < n; ++i)
    x[i] = 0.8f * std::exp(-static_cast<float>(i) / 60.0f) * std::cos(0.3f * static_cast<float>(i));
  return x;
}

void writeWav(const std::string& path, std::uint32_t rate, const std::vector<float>& x)
{
  drum_audio::WavWriter w(path, rate);
  w.write(x.data(), x.size());
  w.commit();
}

// A kit of one drum whose voice is the given WAV.
drum_description::Kit sampleKit(const std::string& sample)
{
  return drum_description::Kit::fromString(R"(frame: base
drums:
  - code: SD
    name: snare
    stick: right
    position: [0.6, -0.2, -0.2]
    radius: 0.15
    shell_depth: 0.1
    colour: [1, 0, 0]
    restitution: 0.5
    synth: {voice: snare, pitch_hz: 180, decay_s: 0.3, gain: 0.5, sample: )" +
                                               sample + "}\n",
                                           "sample kit");
}

SynthConfig quiet()
{
  SynthConfig c;
  c.noise_level = 0.0;
  return c;
}

}  // namespace

TEST(SampleVoice, PlaysTheFilesSamplesScaledByImpactSpeed)
{
  TmpDir dir;
  const auto x = clip(300);
  writeWav(dir / "snare.wav", 44100, x);
  auto config = quiet();
  config.sample_dir = dir.path();
  // The planner's ghost and normal speeds, both below the reference speed, where the level is linear in speed.
  for (const double speed : { 0.12, 0.28 })
  {
    DrumSynth synth(sampleKit("snare.wav"), config);
    ASSERT_TRUE(synth.addHit({ 1000, 0, speed, 0.0 }));
    std::vector<float> out(2000);
    synth.render(out.data(), out.size());
    const float scale = static_cast<float>(speed / config.reference_speed * 0.5 * config.master_gain);
    for (std::size_t i = 0; i < 1000; ++i)
      ASSERT_EQ(out[i], 0.0f) << i;
    for (std::size_t i = 0; i < x.size(); ++i)
      ASSERT_FLOAT_EQ(out[1000 + i], x[i] * scale) << speed << " m/s, sample " << i;
    for (std::size_t i = 1000 + x.size(); i < out.size(); ++i)
      ASSERT_EQ(out[i], 0.0f) << i;
  }
}

TEST(SampleVoice, OverlappingHitsAddUp)
{
  auto voice = SampleVoice(clip(200));
  alignas(32) drum_audio::v8f acc[256] = {};
  voice.strike({ 1.0f, 1.0f, 0.0f });
  voice.render(50, acc);
  voice.strike({ 0.5f, 1.0f, 0.0f });
  voice.render(256 - 50, acc + 50);
  const auto x = clip(200);
  for (std::size_t i = 0; i < 256; ++i)
  {
    const float expected = (i < 200 ? x[i] : 0.0f) + (i >= 50 && i - 50 < 200 ? 0.5f * x[i - 50] : 0.0f);
    EXPECT_NEAR(acc[i][0], expected, 1e-6f) << i;
  }
  EXPECT_FALSE(voice.active());  // both copies have played out
}

TEST(SampleVoice, ManyCopiesFadeTheOldestInsteadOfCuttingIt)
{
  auto voice = SampleVoice(std::vector<float>(10000, 0.01f));
  alignas(32) drum_audio::v8f acc[64] = {};
  for (std::size_t k = 0; k < SampleVoice::kPolyphony + 1; ++k)
  {
    voice.strike({ 1.0f, 1.0f, 0.0f });
    for (auto& a : acc)
      a = drum_audio::splat(0.0f);
    voice.render(64, acc);
  }
  // 17 copies were struck; the first fades over kFadeSamples, so the level falls smoothly from 17 copies.
  float last = acc[63][0];
  double worst = 0.0;
  for (int block = 0; block < 4; ++block)
  {
    for (auto& a : acc)
      a = drum_audio::splat(0.0f);
    voice.render(64, acc);
    for (const auto& a : acc)
    {
      worst = std::max(worst, std::fabs(static_cast<double>(a[0] - last)));
      last = a[0];
    }
  }
  EXPECT_NEAR(last, 0.16f, 1e-4f);  // 16 copies left
  EXPECT_LT(worst, 0.01 / 64.0);    // no step bigger than the fade's slope
}

TEST(SampleVoice, AResampledFileKeepsItsDuration)
{
  TmpDir dir;
  writeWav(dir / "slow.wav", 22050, clip(500));
  const auto voice = SampleVoice::load(dir / "slow.wav", 44100);
  EXPECT_EQ(voice.samples().size(), 1000u);
}

TEST(SampleVoice, AMissingFileIsAnErrorThatNamesIt)
{
  TmpDir dir;
  auto config = quiet();
  config.sample_dir = dir.path();
  try
  {
    DrumSynth synth(sampleKit("nowhere.wav"), config);
    FAIL() << "no error";
  }
  catch (const SynthError& e)
  {
    const std::string what = e.what();
    EXPECT_NE(what.find(dir / "nowhere.wav"), std::string::npos) << what;
    EXPECT_NE(what.find("drum SD"), std::string::npos) << what;
  }
}
