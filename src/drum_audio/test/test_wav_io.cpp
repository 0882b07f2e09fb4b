#include "drum_audio/voice.h"
#include "drum_audio/wav_io.h"
#include "tmp_dir.h"

#include <gtest/gtest.h>
#include <sndfile.h>

#include <cmath>
#include <filesystem>
#include <fstream>

using drum_audio::SynthError;
using drum_audio::WavWriter;

namespace
{

void writeStereo(const std::string& path, int rate, const std::vector<float>& interleaved)
{
  SF_INFO info{};
  info.samplerate = rate;
  info.channels = 2;
  info.format = SF_FORMAT_WAV | SF_FORMAT_FLOAT;
  SNDFILE* f = sf_open(path.c_str(), SFM_WRITE, &info);
  ASSERT_NE(f, nullptr);
  sf_writef_float(f, interleaved.data(), static_cast<sf_count_t>(interleaved.size() / 2));
  sf_close(f);
}

}  // namespace

TEST(WavIo, WritesUnderAPartialNameAndRenamesOnCommit)
{
  TmpDir dir;
  const std::string path = dir / "out.wav";
  {
    WavWriter w(path, 44100);
    const std::vector<float> x = { 0.0f, 0.5f, -0.25f, 1e-7f, -1.0f };
    w.write(x.data(), x.size());
    EXPECT_TRUE(std::filesystem::exists(path + ".partial"));
    EXPECT_FALSE(std::filesystem::exists(path));
    w.commit();
  }
  EXPECT_FALSE(std::filesystem::exists(path + ".partial"));
  const auto wav = drum_audio::readWav(path);
  EXPECT_EQ(wav.sample_rate, 44100u);
  EXPECT_EQ(wav.samples, (std::vector<float>{ 0.0f, 0.5f, -0.25f, 1e-7f, -1.0f }));  // float WAV: exact
}

TEST(WavIo, AnAbandonedWriteLeavesNothing)
{
  TmpDir dir;
  const std::string path = dir / "out.wav";
  {
    WavWriter w(path, 44100, WavWriter::Format::Pcm16);
    const std::vector<float> x(100, 0.1f);
    w.write(x.data(), x.size());
  }
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(path + ".partial"));
  EXPECT_THROW(WavWriter(dir / "no/such/dir/out.wav", 44100), SynthError);
}

TEST(WavIo, ReadsStereoAsTheMeanOfItsChannels)
{
  TmpDir dir;
  writeStereo(dir / "s.wav", 22050, { 0.5f, 0.25f, -1.0f, 0.0f });
  const auto wav = drum_audio::readWav(dir / "s.wav");
  EXPECT_EQ(wav.sample_rate, 22050u);
  EXPECT_EQ(wav.samples, (std::vector<float>{ 0.375f, -0.5f }));
}

TEST(WavIo, ErrorsNameTheFile)
{
  TmpDir dir;
  try
  {
    drum_audio::readWav(dir / "missing.wav");
    FAIL() << "no error";
  }
  catch (const SynthError& e)
  {
    EXPECT_NE(std::string(e.what()).find("missing.wav"), std::string::npos) << e.what();
  }
  std::ofstream(dir / "junk.wav") << "this is not a WAV file at all";
  try
  {
    drum_audio::readWav(dir / "junk.wav");
    FAIL() << "no error";
  }
  catch (const SynthError& e)
  {
    EXPECT_NE(std::string(e.what()).find("junk.wav"), std::string::npos) << e.what();
  }
}

TEST(WavIo, ResamplingKeepsPitchAndDuration)
{
  // A 1 kHz sine at 22050 Hz, resampled to 44100 Hz: twice the samples, still 1 kHz, same level.
  std::vector<float> in(22050);
  for (std::size_t i = 0; i < in.size(); ++i)
    in[i] = 0.5f * static_cast<float>(std::sin(2 * M_PI * 1000.0 * i / 22050.0));
  const auto out = drum_audio::resample(in, 22050, 44100);
  EXPECT_EQ(out.size(), 44100u);
  int crossings = 0;
  double peak = 0.0;
  for (std::size_t i = 2000; i < 42100; ++i)
  {
    crossings += out[i - 1] < 0.0f && out[i] >= 0.0f;
    peak = std::max(peak, std::fabs(static_cast<double>(out[i])));
  }
  EXPECT_NEAR(crossings, 40100.0 / 44.1, 1.5);
  EXPECT_NEAR(peak, 0.5, 0.01);
  // Between the original samples the interpolation follows the sine.
  for (std::size_t i = 2001; i < 42100; i += 97)
    EXPECT_NEAR(out[i], 0.5 * std::sin(2 * M_PI * 1000.0 * i / 44100.0), 2e-3) << i;
  EXPECT_EQ(drum_audio::resample(in, 44100, 44100), in);
}
