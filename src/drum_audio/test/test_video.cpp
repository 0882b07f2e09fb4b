// The video's pieces without a bag or a master: the frame grid, the audio window under it, upscaling, the hit labels,
// and the ffmpeg writer's failure path (nothing left under the final name).
#include "drum_audio/video.h"
#include "drum_audio/voice.h"

#include <gtest/gtest.h>

#include <unistd.h>
#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

using drum_audio::FrameTimeline;
using drum_audio::SynthError;

TEST(FrameTimeline, FramesAtTheirOwnRate)
{
  const FrameTimeline t = drum_audio::frameTimeline({ 20000000, 40000000, 60000000, 80000000 });
  EXPECT_EQ(t.first_ns, 20000000);
  EXPECT_EQ(t.period_ns, 20000000);
  EXPECT_EQ(t.source, (std::vector<std::size_t>{ 0, 1, 2, 3 }));
  EXPECT_EQ(t.durationNs(), 80000000);
  EXPECT_EQ(t.slotNs(3), 80000000);
  EXPECT_EQ(t.repeated, 0u);
}

TEST(FrameTimeline, AMissingFrameRepeatsTheOneBeforeAndADuplicateIsDropped)
{
  // 30 Hz-ish period of 33333333 ns; the fourth frame is missing and the second comes twice.
  const std::int64_t p = 33333333;
  const FrameTimeline t = drum_audio::frameTimeline({ 0, p, p, 2 * p, 4 * p, 5 * p });
  EXPECT_EQ(t.period_ns, p);
  EXPECT_EQ(t.source, (std::vector<std::size_t>{ 0, 1, 2, 2, 3, 4 }));
  EXPECT_EQ(t.repeated, 1u);
  EXPECT_EQ(t.dropped, 1u);
}

TEST(FrameTimeline, AFrameOffTheGridOrTooFewFramesAreErrors)
{
  EXPECT_THROW(drum_audio::frameTimeline({ 0, 20000000, 40000000, 50000000, 60000000, 80000000, 100000000 }),
               SynthError);
  EXPECT_THROW(drum_audio::frameTimeline({ 0 }), SynthError);
  EXPECT_THROW(drum_audio::frameTimeline({}), SynthError);
}

TEST(Audio, SampleOfASimTimeAndTheWindowUnderTheFrames)
{
  EXPECT_EQ(drum_audio::sampleAt(0, 44100), 0u);
  EXPECT_EQ(drum_audio::sampleAt(20000000, 44100), 882u);
  EXPECT_EQ(drum_audio::sampleAt(1000000000, 44100), 44100u);
  EXPECT_EQ(drum_audio::sampleAt(11337, 44100), 0u);  // 0.49997 samples
  EXPECT_EQ(drum_audio::sampleAt(11338, 44100), 1u);  // 0.50001 samples
  // A stream of samples 10..14 (values 10..14), seen from sample 8 for 9 samples: silence around it.
  const std::vector<float> stream{ 10, 11, 12, 13, 14 };
  EXPECT_EQ(drum_audio::audioWindow(stream, 10, 8, 9), (std::vector<float>{ 0, 0, 10, 11, 12, 13, 14, 0, 0 }));
  EXPECT_EQ(drum_audio::audioWindow(stream, 10, 12, 2), (std::vector<float>{ 12, 13 }));
  EXPECT_EQ(drum_audio::audioWindow(stream, 10, 20, 2), (std::vector<float>{ 0, 0 }));
}

TEST(Picture, NearestNeighbourUpscalingByAnIntegerFactor)
{
  const std::vector<std::uint8_t> rgb{ 1, 2, 3, 4, 5, 6 };  // 2x1: two pixels
  const auto big = drum_audio::upscaleNearest(rgb.data(), 2, 1, 3);
  ASSERT_EQ(big.size(), 6u * 3 * 3);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 6; ++x)
      for (int c = 0; c < 3; ++c)
        EXPECT_EQ(big[(y * 6 + x) * 3 + c], x < 3 ? 1 + c : 4 + c) << x << "," << y;
}

TEST(Picture, AHitLightsItsDrumsLabelFor150Ms)
{
  const std::vector<std::pair<std::int64_t, std::size_t>> hits{ { 1000, 1 }, { 5000, 0 } };
  EXPECT_EQ(drum_audio::litDrums(hits, 999, 150, 3), (std::vector<bool>{ false, false, false }));
  EXPECT_EQ(drum_audio::litDrums(hits, 1000, 150, 3), (std::vector<bool>{ false, true, false }));
  EXPECT_EQ(drum_audio::litDrums(hits, 1149, 150, 3), (std::vector<bool>{ false, true, false }));
  EXPECT_EQ(drum_audio::litDrums(hits, 1150, 150, 3), (std::vector<bool>{ false, false, false }));
  EXPECT_EQ(drum_audio::litDrums(hits, 5100, 150, 3), (std::vector<bool>{ true, false, false }));

  const int width = 120, strip = drum_audio::labelStripHeight(8);
  EXPECT_EQ(strip, 32);
  EXPECT_EQ(drum_audio::labelStripHeight(1) % 2, 0);
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(width) * strip * 3, 0);
  const std::vector<drum_audio::DrumLabel> labels{ { "SD", { 242, 13, 13 } }, { "HH", { 242, 230, 13 } } };
  drum_audio::drawLabelStrip(rgb, width, 0, strip, labels, { true, false });
  auto px = [&](int x, int y) {
    const std::size_t i = (static_cast<std::size_t>(y) * width + x) * 3;
    return std::array<int, 3>{ rgb[i], rgb[i + 1], rgb[i + 2] };
  };
  // The lit box (left half) is the snare's red at its corner; the unlit one dark grey, with its code in yellow.
  EXPECT_EQ(px(3, 3), (std::array<int, 3>{ 242, 13, 13 }));
  EXPECT_EQ(px(63, 3), (std::array<int, 3>{ 48, 48, 48 }));
  int yellow = 0;
  for (int y = 0; y < strip; ++y)
    for (int x = 60; x < 120; ++x)
      yellow += px(x, y) == std::array<int, 3>{ 242, 230, 13 };
  EXPECT_GT(yellow, 10);
}

TEST(Mp4Writer, AFailingFfmpegLeavesNothingBehind)
{
  const auto dir = std::filesystem::temp_directory_path() / ("test_video_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string out = (dir / "out.mp4").string();
  drum_audio::Mp4Writer::Options o;
  o.width = 16;
  o.height = 16;
  o.frame_period_ns = 20000000;
  o.audio_wav = (dir / "missing.wav").string();
  o.ffmpeg = (dir / "no-such-ffmpeg").string();
  {
    drum_audio::Mp4Writer w(out, o);
    try
    {
      for (int k = 0; k < 50; ++k)
        w.writeFrame(std::vector<std::uint8_t>(16 * 16 * 3, 0));
      w.commit();
      ADD_FAILURE() << "no error from a missing ffmpeg";
    }
    catch (const SynthError& e)
    {
      EXPECT_NE(std::string(e.what()).find("out.mp4"), std::string::npos) << e.what();
    }
  }
  EXPECT_FALSE(std::filesystem::exists(out));
  EXPECT_FALSE(std::filesystem::exists(out + ".partial"));
  EXPECT_THROW(drum_audio::Mp4Writer(out,
                                     [&] {
                                       auto odd = o;
                                       odd.width = 15;
                                       return odd;
                                     }()),
               SynthError);
  std::filesystem::remove_all(dir);
}
