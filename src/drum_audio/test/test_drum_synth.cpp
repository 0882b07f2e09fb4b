#include "drum_audio/drum_synth.h"
#include "drum_audio/timebase.h"
#include "spectrum.h"

#include "drum_tabs/tab.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <map>
#include <random>

using drum_audio::DrumSynth;
using drum_audio::Hit;
using drum_audio::sampleAtNanos;
using drum_audio::SynthConfig;

namespace
{

const drum_description::Kit& kit()
{
  static const auto k = drum_description::Kit::fromFile(std::string(DRUM_DESCRIPTION_DIR) + "/config/kit.yaml");
  return k;
}

SynthConfig quiet()
{
  SynthConfig c;
  c.noise_level = 0.0;
  return c;
}

// Renders `seconds` with the hits, in chunks of `chunk` samples, adding each hit only when the chunk that
// holds it comes up (as the node does); chunk 0: everything added first, one render call.
std::vector<float> render(const SynthConfig& config, const std::vector<Hit>& hits, std::size_t total,
                          std::size_t chunk = 0)
{
  DrumSynth synth(kit(), config);
  std::vector<float> out(total);
  if (chunk == 0)
  {
    for (const Hit& h : hits)
      EXPECT_TRUE(synth.addHit(h));
    synth.render(out.data(), total);
    return out;
  }
  std::size_t next = 0;
  for (std::size_t pos = 0; pos < total; pos += chunk)
  {
    const std::size_t n = std::min(chunk, total - pos);
    for (; next < hits.size() && hits[next].sample < pos + n; ++next)
      EXPECT_TRUE(synth.addHit(hits[next]));
    synth.render(out.data() + pos, n);
  }
  return out;
}

std::vector<Hit> groove(std::size_t seconds, std::uint32_t seed)
{
  std::mt19937 rng(seed);
  std::vector<Hit> hits;
  for (std::uint64_t ns = 20000000; ns < seconds * 1000000000ull; ns += 62500000 + rng() % 40000000)
    for (std::size_t drum = 0; drum < 6; ++drum)
      if (rng() % 3 == 0)
        hits.push_back(
            { sampleAtNanos(ns + rng() % 1000, 44100), drum, 0.3 + (rng() % 1000) * 0.0022, (rng() % 100) * 0.009 });
  return hits;
}

double rms(const std::vector<float>& x, std::size_t from, std::size_t n)
{
  double e = 0.0;
  for (std::size_t i = from; i < from + n; ++i)
    e += static_cast<double>(x[i]) * x[i];
  return std::sqrt(e / n);
}

}  // namespace

TEST(DrumSynth, EveryHitStartsExactlyAtRoundTTimesTheSampleRate)
{
  // Hits 5 s apart (every drum rings out to exact silence in between), at stamps that fall anywhere
  // between samples: the first non-zero sample of each is round(t * 44100).
  DrumSynth synth(kit(), quiet());
  std::vector<std::uint64_t> onsets;
  std::uint64_t ns = 250000000;
  const std::uint64_t offsets[] = { 0, 11337, 11338, 22675, 1, 5000, 17000, 22676, 3, 11339, 20000, 999 };
  for (int k = 0; k < 12; ++k)
  {
    const std::uint64_t stamp = ns + offsets[k];
    onsets.push_back(sampleAtNanos(stamp, 44100));
    ASSERT_TRUE(synth.addHit({ onsets.back(), static_cast<std::size_t>(k % 6), 0.3 + 0.2 * k, 0.05 * k }));
    ns += 5000000000ull;
  }
  std::vector<float> out(sampleAtNanos(ns, 44100));
  synth.render(out.data(), out.size());
  std::size_t from = 0;
  for (std::size_t k = 0; k < onsets.size(); ++k)
  {
    std::size_t first = from;
    while (first < out.size() && out[first] == 0.0f)
      ++first;
    EXPECT_EQ(first, onsets[k]) << "hit " << k << " on " << kit().drums()[k % 6].code;
    // ... and then the drum rings out to exact silence before the next hit.
    std::size_t last = first;
    for (std::size_t i = first; i < out.size() && i < first + 5 * 44100 - 100; ++i)
      if (out[i] != 0.0f)
        last = i;
    EXPECT_LT(last, first + 5 * 44100 - 100) << "hit " << k << " never fell silent";
    from = last + 1;
  }
}

TEST(DrumSynth, RenderingInChunksGivesTheSameBitsAsAtOnce)
{
  const auto hits = groove(6, 1);
  const SynthConfig config;  // noise floor on
  const std::size_t total = 6 * 44100;
  const auto once = render(config, hits, total);
  for (std::size_t chunk :
       { std::size_t{ 441 }, std::size_t{ 1 }, std::size_t{ 64 }, std::size_t{ 1000 }, std::size_t{ 257 } })
  {
    const auto chunked = render(config, hits, chunk == 1 ? 44100 : total, chunk);
    ASSERT_EQ(std::memcmp(chunked.data(), once.data(), chunked.size() * sizeof(float)), 0) << "chunks of " << chunk;
  }
}

TEST(DrumSynth, SameHitsAndSeedGiveTheSameSamplesAnotherSeedOtherNoise)
{
  const auto hits = groove(2, 2);
  SynthConfig a, b;
  b.seed = 99;
  const auto x = render(a, hits, 88200), y = render(a, hits, 88200), z = render(b, hits, 88200);
  EXPECT_EQ(std::memcmp(x.data(), y.data(), x.size() * sizeof(float)), 0);
  EXPECT_NE(std::memcmp(x.data(), z.data(), x.size() * sizeof(float)), 0);
  // Before the first hit there is only the noise floor: present, at its level.
  EXPECT_NEAR(rms(x, 0, 800), a.noise_level, 0.3 * a.noise_level);
}

TEST(DrumSynth, LoudnessGrowsWithImpactSpeed)
{
  for (std::size_t drum = 0; drum < kit().drums().size(); ++drum)
  {
    double last = 0.0;
    for (double speed : { 0.08, 0.12, 0.2, 0.28, 0.4, 0.6 })  // the planner's ghost to beyond its accent
    {
      const auto x = render(quiet(), { { 100, drum, speed, 0.2 } }, 100 + 4410);
      const double level = rms(x, 100, 4410);
      EXPECT_GT(level, 1.2 * last) << kit().drums()[drum].code << " at " << speed << " m/s";
      last = level;
    }
  }
}

namespace
{
// Power-weighted spectral centroid of the first 0.37 s of one hit, where the planner's strokes land (strike_radius).
double centroidHz(std::size_t drum, double speed)
{
  const auto x = render(quiet(), { { 0, drum, speed, SynthConfig{}.strike_radius } }, 1 << 14);
  return spectrum::centroid(spectrum::power(x, 0, 1 << 14), 44100);
}
}  // namespace

TEST(DrumSynth, HarderStrikesAreBrighter)
{
  for (std::size_t drum = 0; drum < kit().drums().size(); ++drum)
  {
    const double ghost = centroidHz(drum, 0.12), accent = centroidHz(drum, 0.4);
    EXPECT_GT(accent, 1.01 * ghost) << kit().drums()[drum].code;
    std::printf("[ measure  ] %s spectral centroid %.0f Hz at 0.12 m/s, %.0f Hz at 0.4 m/s\n",
                kit().drums()[drum].code.c_str(), ghost, accent);
  }
}

TEST(DrumSynth, TheDrumsSoundDifferent)
{
  // At the planner's ghost, normal and accent speeds.
  for (double speed : { 0.12, 0.28, 0.4 })
  {
    std::map<std::string, double> centroid;
    for (std::size_t drum = 0; drum < kit().drums().size(); ++drum)
    {
      centroid[kit().drums()[drum].code] = centroidHz(drum, speed);
    }
    for (const auto& [code, c] : centroid)
      std::printf("[ measure  ] %s at %.2f m/s: spectral centroid %.0f Hz\n", code.c_str(), speed, c);
    EXPECT_GT(centroid["HH"], centroid["SD"]) << speed << " m/s";
    EXPECT_GT(centroid["CC"], centroid["SD"]) << speed << " m/s";
    EXPECT_GT(centroid["SD"], centroid["T1"]) << speed << " m/s";
    EXPECT_GT(centroid["SD"], centroid["T2"]) << speed << " m/s";
    EXPECT_GT(centroid["T1"], centroid["T2"]) << speed << " m/s";  // the higher tom is higher
  }
}

TEST(DrumSynth, EachTomsDominantFrequencyIsItsPitchWhereThePlannerStrikes)
{
  // Off centre the modes with nodal diameters sound too; the fundamental must still be the strongest.
  for (std::size_t drum = 0; drum < kit().drums().size(); ++drum)
  {
    const auto& d = kit().drums()[drum];
    if (d.code != "T1" && d.code != "T2")
      continue;
    const std::size_t n = 1 << 16;
    const auto x = render(quiet(), { { 0, drum, 0.28, SynthConfig{}.strike_radius } }, n);
    const double best_f = spectrum::dominant(spectrum::power(x, 0, n), 44100, 40.0, 2000.0);
    EXPECT_NEAR(best_f, d.synth.pitch_hz, 0.02 * d.synth.pitch_hz) << d.code;
    std::printf("[ measure  ] %s struck at radius %.1f: dominant frequency %.1f Hz, pitch %.0f Hz\n", d.code.c_str(),
                SynthConfig{}.strike_radius, best_f, d.synth.pitch_hz);
  }
}

TEST(DrumSynth, EveryDrumAtOnceAtFullSpeedNeverClips)
{
  for (const auto& [speed, reps] :
       std::vector<std::pair<double, int>>{ { 2.0, 1 }, { 2.0, 8 }, { 2.5, 8 }, { 6.0, 8 } })
  {
    std::vector<Hit> hits;
    for (std::size_t drum = 0; drum < 6; ++drum)
      for (int rep = 0; rep < reps; ++rep)  // and again every 20 ms, to pile up
        hits.push_back({ 1000 + 882u * rep, drum, speed, 0.3 });
    DrumSynth synth(kit(), SynthConfig{});
    for (const Hit& h : hits)
      synth.addHit(h);
    std::vector<float> out(44100);
    synth.render(out.data(), out.size());
    float peak = 0.0f;
    for (float v : out)
      peak = std::max(peak, std::fabs(v));
    EXPECT_LE(peak, static_cast<float>(synth.config().limiter_threshold));
    std::printf("[ measure  ] every drum at once, %d times at %.1f m/s: peak before the limiter %.3f, after %.3f\n",
                reps, speed, static_cast<double>(synth.limiterStats().peak_in), static_cast<double>(peak));
  }
}

TEST(DrumSynth, ADenseGrooveStaysClearOfTheLimiter)
{
  // Headroom: both sticks on every sixteenth at 120 bpm, at the planner's accent speed, every drum
  // ringing, and the limiter never has to act.
  std::vector<Hit> hits;
  const std::size_t left[] = { 1, 2, 4 }, right[] = { 0, 3, 5 };
  for (int k = 0; k < 64; ++k)
  {
    const std::uint64_t at = 1000 + 5512u * k;
    hits.push_back({ at, left[k % 3], drum_tabs::impactSpeedOf(1.0f), 0.2 });
    hits.push_back({ at, right[(k / 2) % 3], drum_tabs::impactSpeedOf(1.0f), 0.2 });
  }
  DrumSynth synth(kit(), SynthConfig{});
  for (const Hit& h : hits)
    synth.addHit(h);
  std::vector<float> out(6 * 44100);
  synth.render(out.data(), out.size());
  std::printf("[ measure  ] dense groove of accents: peak %.3f, limited samples %llu\n",
              static_cast<double>(synth.limiterStats().peak_in),
              static_cast<unsigned long long>(synth.limiterStats().limited));
  EXPECT_EQ(synth.limiterStats().limited, 0u);
}

TEST(DrumSynth, HitsOfOneDrumAddUp)
{
  // The second of two snare hits 5 ms apart adds to the ringing of the first (linear superposition),
  // with no click: the mix is the sum of the two alone (to float rounding, -100 dB).
  const std::vector<Hit> a = { { 1000, 0, 0.4, 0.2 } }, b = { { 1220, 0, 0.28, 0.3 } };  // an accent, then a normal hit
  const auto x = render(quiet(), { a[0], b[0] }, 8000), xa = render(quiet(), a, 8000), xb = render(quiet(), b, 8000);
  for (std::size_t i = 0; i < x.size(); ++i)
    ASSERT_NEAR(x[i], xa[i] + xb[i], 1e-5) << i;
}

TEST(DrumSynth, ResetContinuesTheStreamAnywhere)
{
  // A synth that starts late (a node started mid-trial, or a resync) renders the same noise floor as one
  // that ran from sample 0, and a hit there sounds the same.
  SynthConfig config;
  DrumSynth early(kit(), config), late(kit(), config);
  std::vector<float> a(30000), b(10000);
  early.addHit({ 25000, 3, 1.0, 0.0 });
  early.render(a.data(), a.size());
  late.reset(20000);
  EXPECT_EQ(late.position(), 20000u);
  late.addHit({ 25000, 3, 1.0, 0.0 });
  late.render(b.data(), b.size());
  ASSERT_EQ(std::memcmp(a.data() + 20000, b.data(), b.size() * sizeof(float)), 0);
}

TEST(DrumSynth, ATrialSoundsTheSameWhereverItStarts)
{
  // startTrial: the same hits, relative to the trial's first sample, give the same samples (noise floor
  // and drum noise included) whatever came before in the stream.
  SynthConfig config;
  DrumSynth first(kit(), config), later(kit(), config);
  std::vector<float> a(20000), b(20000), before(7000);
  first.startTrial(0);
  later.addHit({ 100, 2, 2.0, 0.0 });  // a crash still ringing when the next trial starts
  later.render(before.data(), before.size());
  later.startTrial(7000);
  for (std::size_t drum = 0; drum < 6; ++drum)
  {
    first.addHit({ 500 + 1000 * drum, drum, 1.2, 0.3 });
    later.addHit({ 7000 + 500 + 1000 * drum, drum, 1.2, 0.3 });
  }
  first.render(a.data(), a.size());
  later.render(b.data(), b.size());
  ASSERT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0);
}

TEST(DrumSynth, RefusesHitsInThePastAndBadHits)
{
  DrumSynth synth(kit(), quiet());
  std::vector<float> out(100);
  synth.render(out.data(), out.size());
  EXPECT_FALSE(synth.addHit({ 99, 0, 1.0, 0.0 }));
  EXPECT_TRUE(synth.addHit({ 100, 0, 1.0, 0.0 }));
  EXPECT_FALSE(synth.addHit({ 200, 6, 1.0, 0.0 }));
  EXPECT_FALSE(synth.addHit({ 200, 0, std::nan(""), 0.0 }));
  EXPECT_TRUE(synth.addHit({ 200, 0, 0.0, 0.0 }));  // a touch with no speed: silent, not an error
  EXPECT_EQ(synth.pendingHits(), 1u);
  EXPECT_EQ(synth.drumIndex("CC"), 2u);
  EXPECT_EQ(synth.drumIndex("BD"), DrumSynth::kNoDrum);
  EXPECT_DOUBLE_EQ(synth.radiusFraction(0, 0.09, 0.12), 1.0);  // 0.15 m from the centre of a 0.15 m snare
  EXPECT_DOUBLE_EQ(synth.radiusFraction(0, 0.0, 0.075), 0.5);
}
