// The kit's synthesiser: one voice per drum, the noise lanes (drum noise and the background noise floor),
// and the limiter, rendered as one stream of samples indexed from sim time 0.
//
// Rendering is chunk-invariant: the output depends only on the hits, the configuration and the seed,
// never on how render() calls cut the stream (the node renders window by window, synth_score all at once;
// both give the same bits). That holds because every decision that changes state (a strike, a voice
// falling silent) happens at a fixed sample index: strikes at their onset, housekeeping every kBlock
// samples counted from sample 0.
#pragma once

#include "drum_audio/limiter.h"
#include "drum_audio/mode_bank.h"
#include "drum_audio/noise_bank.h"
#include "drum_audio/simd.h"
#include "drum_audio/synth_config.h"
#include "drum_audio/voice.h"
#include "drum_description/kit.h"

#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace drum_audio
{

struct Hit
{
  std::uint64_t sample = 0;  // onset: round(t * sample_rate)
  std::size_t drum = 0;      // index into the kit's drums
  double speed = 0.0;        // normal impact speed, m/s
  double radius = 0.0;       // contact point's distance from the centre, as a fraction of the drum's radius
};

class DrumSynth
{
public:
  static constexpr std::size_t kBlock = 256;  // samples between housekeeping (and the most one step renders)
  static constexpr std::size_t kNoDrum = std::numeric_limits<std::size_t>::max();

  // Loads any WAV samples the kit names (relative paths against config.sample_dir). Throws SynthError.
  DrumSynth(const drum_description::Kit& kit, const SynthConfig& config);
  ~DrumSynth();

  const SynthConfig& config() const { return config_; }
  std::uint32_t sampleRate() const { return config_.sample_rate; }
  std::size_t drumCount() const { return drums_.size(); }
  const drum_description::Drum& drum(std::size_t index) const { return drums_[index]; }
  std::size_t drumIndex(const std::string& code) const;
  // The radius fraction of a contact point (x, y in the drum's frame, metres).
  double radiusFraction(std::size_t drum, double x, double y) const;

  // Sample index of the next render().
  std::uint64_t position() const { return position_; }
  // Silences everything, forgets pending hits, and continues the stream at `position` (the noise floor
  // there is what it would have been anyway: it depends on the sample index only).
  void reset(std::uint64_t position);
  // Like reset(), and the stream's sample grid (noise, housekeeping blocks) starts over as at sample 0: what
  // follows depends only on the hits from here on and the seed, wherever in the stream a trial starts.
  void startTrial(std::uint64_t position);

  // Schedules a hit. false (and nothing scheduled) when its onset is before position(), the drum index is
  // out of range or the speed is not finite; a speed <= 0 is a silent touch and is accepted.
  bool addHit(const Hit& hit);
  std::size_t pendingHits() const { return pending_.size() - head_; }

  // Renders samples [position(), position() + n) into out and advances. Never allocates.
  void render(float* out, std::size_t n);

  // The Strike that a hit of this speed and radius makes (level, hardness), for tests and tools.
  Strike strikeOf(std::size_t drum, double speed, double radius) const;

  const ModeBank& modes() const { return modes_; }
  const LimiterStats& limiterStats() const { return limiter_.stats(); }
  void clearLimiterStats() { limiter_.clearStats(); }
  bool silent() const;

private:
  void housekeeping();
  void finish(std::size_t n, float* out);

  SynthConfig config_;
  std::vector<drum_description::Drum> drums_;
  ModeBank modes_;
  NoiseBank noise_;
  std::vector<std::unique_ptr<Voice>> voices_;
  std::vector<Voice*> rendering_;  // the voices that render by themselves (WAV samples)
  Limiter limiter_;
  float threshold_;
  std::vector<Hit> pending_;  // by onset; hits of one onset in the order they were added
  std::size_t head_ = 0;
  std::uint64_t position_ = 0;
  std::uint64_t origin_ = 0;  // the trial's first sample: noise and housekeeping blocks count from it
  std::uint64_t last_housekeeping_ = std::numeric_limits<std::uint64_t>::max();
  alignas(32) v8f acc_[kBlock];
};

}  // namespace drum_audio
