// The mix's last stage: a peak limiter with no look-ahead, so that it adds no latency and cannot move an
// onset. Below the threshold it does nothing at all (gain exactly 1); a peak above it is brought down in
// the same sample (instant attack) and the gain recovers with the release time.
#pragma once

#include <cmath>
#include <cstdint>

namespace drum_audio
{

struct LimiterStats
{
  float peak_in = 0.0f;  // loudest sample before limiting
  float min_gain = 1.0f;
  std::uint64_t limited = 0;  // samples whose gain was below 1
};

class Limiter
{
public:
  Limiter(float threshold, double release_s, double sample_rate)
    : threshold_(threshold)
    , release_(static_cast<float>(std::exp(-1.0 / (release_s * sample_rate))))
  {
  }

  float process(float x)
  {
    const float a = std::fabs(x);
    stats_.peak_in = a > stats_.peak_in ? a : stats_.peak_in;
    const float held = envelope_ * release_;
    const float env = a > held ? a : held;
    if (!(env > threshold_))
    {
      // While the envelope is below the threshold its value cannot matter (a new peak above the threshold
      // replaces it), so it is dropped: the state stays the same however the stream is cut into chunks.
      envelope_ = 0.0f;
      return x;
    }
    envelope_ = env;
    const float gain = threshold_ / env;
    stats_.min_gain = gain < stats_.min_gain ? gain : stats_.min_gain;
    ++stats_.limited;
    // x * threshold / |x| can round a hair above the threshold.
    const float y = x * gain;
    return y > threshold_ ? threshold_ : (y < -threshold_ ? -threshold_ : y);
  }

  bool idle() const { return envelope_ == 0.0f; }
  // For a block that bypassed process() because it stayed below the threshold.
  void notePeak(float peak) { stats_.peak_in = peak > stats_.peak_in ? peak : stats_.peak_in; }
  void reset() { envelope_ = 0.0f; }
  const LimiterStats& stats() const { return stats_; }
  void clearStats() { stats_ = LimiterStats{}; }

private:
  float threshold_;
  float release_;
  float envelope_ = 0.0f;
  LimiterStats stats_;
};

}  // namespace drum_audio
