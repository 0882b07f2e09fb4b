#include "drum_audio/synth_config.h"
#include "drum_audio/voice.h"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <set>

using drum_audio::SynthConfig;
using drum_audio::SynthError;

namespace
{

const std::string kFile = std::string(DRUM_AUDIO_DIR) + "/config/synth.yaml";

std::string errorOf(const std::string& text)
{
  try
  {
    SynthConfig::fromYaml(text, "x.yaml");
  }
  catch (const SynthError& e)
  {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST(SynthConfig, TheShippedFileHoldsTheBuiltInDefaultsAndEveryKey)
{
  // drum_synth run without the launch file falls back on the built-in defaults: they must be the file's.
  const SynthConfig file = SynthConfig::fromFile(kFile), defaults;
  EXPECT_EQ(file.sample_rate, defaults.sample_rate);
  EXPECT_EQ(file.noise_level, defaults.noise_level);
  EXPECT_EQ(file.seed, defaults.seed);
  EXPECT_EQ(file.reference_speed, defaults.reference_speed);
  EXPECT_EQ(file.loudness_exponent, defaults.loudness_exponent);
  EXPECT_EQ(file.max_level, defaults.max_level);
  EXPECT_EQ(file.master_gain, defaults.master_gain);
  EXPECT_EQ(file.limiter_threshold, defaults.limiter_threshold);
  EXPECT_EQ(file.limiter_release_s, defaults.limiter_release_s);
  EXPECT_EQ(file.strike_radius, defaults.strike_radius);
  EXPECT_EQ(file.silence_db, defaults.silence_db);
  EXPECT_EQ(file.sample_dir, defaults.sample_dir);
  std::set<std::string> in_file;
  for (const auto& item : YAML::LoadFile(kFile))
    in_file.insert(item.first.as<std::string>());
  EXPECT_EQ(in_file, std::set<std::string>(SynthConfig::keys().begin(), SynthConfig::keys().end()));
}

TEST(SynthConfig, ReadsValues)
{
  const auto c = SynthConfig::fromYaml("sample_rate: 48000\nnoise_level: 0\nseed: 42\nsample_dir: /x\n", "x.yaml");
  EXPECT_EQ(c.sample_rate, 48000u);
  EXPECT_EQ(c.noise_level, 0.0);
  EXPECT_EQ(c.seed, 42u);
  EXPECT_EQ(c.sample_dir, "/x");
  EXPECT_EQ(c.master_gain, SynthConfig{}.master_gain);
}

TEST(SynthConfig, ErrorsNameTheFileAndTheProblem)
{
  EXPECT_EQ(errorOf("noise_levle: 0.1\n"), "x.yaml:1: unknown parameter 'noise_levle'");
  EXPECT_EQ(errorOf("seed: 1\nnoise_level: loud\n"), "x.yaml:2: 'noise_level' has the wrong type");
  EXPECT_EQ(errorOf("noise_level: -1\n"), "x.yaml: noise_level must lie in 0..1");
  EXPECT_EQ(errorOf("limiter_threshold: 1.5\n"), "x.yaml: limiter_threshold must lie in (0, 1]");
  EXPECT_EQ(errorOf("sample_rate: 100\n"), "x.yaml: sample_rate must lie in 8000..384000 Hz");
  EXPECT_EQ(errorOf("seed: -3\n"), "x.yaml: seed must not be negative");
  EXPECT_EQ(errorOf("[1, 2]\n"), "x.yaml: expected a mapping of synth parameters");
  EXPECT_NE(errorOf("a: [\n").find("x.yaml:"), std::string::npos);
  EXPECT_THROW(SynthConfig::fromFile("/nonexistent/synth.yaml"), SynthError);
}
