#include "drum_description/kit.h"

#include <gtest/gtest.h>

using drum_description::Kit;
using drum_description::KitError;

namespace
{
const char* kTwoDrums = R"(frame: base
drums:
  - {code: SD, name: snare, stick: right, position: [0.6, -0.2, -0.1], radius: 0.15, shell_depth: 0.1,
     colour: [1, 0, 0], restitution: 0.5, synth: {voice: snare, pitch_hz: 180, decay_s: 0.3}}
  - {code: HH, name: hihat, stick: left, position: [0.6, 0.4, 0.0], radius: 0.13, shell_depth: 0.02,
     colour: [1, 1, 0], restitution: 0.3, synth: {voice: hihat, pitch_hz: 400, decay_s: 0.1, gain: 0.5}}
)";

std::string errorOf(const std::string& text)
{
  try
  {
    Kit::fromString(text, "kit.yaml");
  }
  catch (const KitError& e)
  {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Kit, ParsesDrums)
{
  const Kit kit = Kit::fromString(kTwoDrums, "kit.yaml");
  EXPECT_EQ(kit.frame(), "base");
  ASSERT_EQ(kit.drums().size(), 2u);
  EXPECT_EQ(kit.codeList(), "SD HH");
  const auto* hh = kit.find("HH");
  ASSERT_NE(hh, nullptr);
  EXPECT_EQ(hh->stick, "left");
  EXPECT_DOUBLE_EQ(hh->synth.gain, 0.5);
  EXPECT_DOUBLE_EQ(hh->synth.noise_decay_s, 0.1);  // defaults to decay_s
  EXPECT_EQ(kit.find("BD"), nullptr);
}

TEST(Kit, ErrorsNameFileLineAndColumn)
{
  std::string bad = kTwoDrums;
  bad.replace(bad.find("stick: left"), 11, "stick: both");
  EXPECT_EQ(errorOf(bad).rfind("kit.yaml:5:", 0), 0u) << errorOf(bad);
  EXPECT_NE(errorOf(bad).find("stick must be 'left' or 'right'"), std::string::npos);

  std::string negative = kTwoDrums;
  negative.replace(negative.find("radius: 0.15"), 12, "radius: -1.0");
  EXPECT_NE(errorOf(negative).find("'radius' must be positive"), std::string::npos) << errorOf(negative);

  EXPECT_NE(errorOf("frame: base\ndrums: [").find("kit.yaml:2:"), std::string::npos) << errorOf("drums: [");
  EXPECT_NE(errorOf("frame: base\n").find("has no 'drums'"), std::string::npos);

  std::string twice = kTwoDrums;
  twice.replace(twice.find("code: HH"), 8, "code: SD");
  EXPECT_NE(errorOf(twice).find("appears twice"), std::string::npos);
}

TEST(Kit, TheShippedKitHasTheSixPiecesOfTheOriginal)
{
  const Kit kit = Kit::fromFile(std::string(DRUM_DESCRIPTION_DIR) + "/config/kit.yaml");
  EXPECT_EQ(kit.codeList(), "SD HH CC RC T1 T2");
  for (const char* code : { "HH", "CC", "T1" })
    EXPECT_EQ(kit.find(code)->stick, "left") << code;
  for (const char* code : { "SD", "RC", "T2" })
    EXPECT_EQ(kit.find(code)->stick, "right") << code;
}

TEST(Kit, MissingFileIsReported)
{
  EXPECT_THROW(Kit::fromFile("/nonexistent/kit.yaml"), KitError);
}
