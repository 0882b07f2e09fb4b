// Noise: the drums' own (the snare's wires, a cymbal's wash, a tom's stick noise), eight lanes to a
// vector, and the background noise floor. Every noise sample is a function of (seed, lane, absolute
// sample index) alone, so the noise never depends on where rendering started or how it was cut into
// chunks, and a silent lane costs nothing and cannot fall out of step.
//
// - The floor is white noise: an integer hash of the seed and the sample index, computed eight samples at
//   a time.
// - A drum's noise is white noise through its band-pass filter, times an envelope that a hit raises and
//   that decays exponentially (overlapping hits add up like the modes do). The filtered noise is computed
//   once, as the periodic steady state of the filter over a 2^18-sample (5.9 s) period, and read back by
//   sample index: a drum's noise burst is far shorter than the period, so the repetition is inaudible,
//   and the hot loop is one load and a multiply per eight lanes instead of a recursive filter.
#pragma once

#include "drum_audio/simd.h"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace drum_audio
{

class NoiseBank
{
public:
  static constexpr std::size_t kPeriodBits = 18;
  static constexpr std::size_t kPeriod = std::size_t{ 1 } << kPeriodBits;

  explicit NoiseBank(std::uint64_t seed = 0) : seed_(seed) {}

  // A lane of noise through a two-pole band-pass at centre_hz with bandwidth_hz (and a zero at DC), scaled
  // to an RMS of 1 for an envelope of 1, whose envelope falls by 60 dB in decay_s. centre_hz <= 0: white.
  std::size_t addLane(double centre_hz, double bandwidth_hz, double decay_s, double sample_rate);
  std::size_t size() const { return lanes_; }
  // Computes the lanes' noise (once per process for a given seed and set of lanes: synths with the same
  // kit share it). Call after the last addLane and before render.
  void prepare();

  // The white noise floor's RMS (0: off).
  void setFloor(double rms) { floor_gain_ = static_cast<float>(rms * 1.7320508075688772); }
  bool floorOn() const { return floor_gain_ > 0.0f; }

  // Raises a lane's envelope by `rms`, from the next rendered sample on.
  void excite(std::size_t lane, float rms);

  // Adds samples [first_sample, first_sample + n) of every drum lane to acc.
  void render(std::uint64_t first_sample, std::size_t n, v8f* acc);
  // Adds the floor's samples [first_sample, first_sample + n) to out.
  void renderFloor(std::uint64_t first_sample, std::size_t n, float* out) const;

  // Envelopes below `threshold` become exact zeros; a group with none left stops.
  void housekeeping(float threshold);
  bool active() const { return !active_.empty(); }
  void reset();

  // The white noise of the floor at a sample, before its gain (uniform in [-1, 1)); for tests.
  float floorNoise(std::uint64_t sample) const;

private:
  // alignas: without AVX enabled GCC aligns a 32-byte vector to 16 only, but the AVX2 path loads whole
  // aligned vectors.
  struct alignas(32) Row
  {
    v8f v;
  };
  using Table = std::vector<Row>;  // kPeriod rows: the filtered noise of a group's lanes
  struct alignas(32) Group
  {
    v8f env;
    v8f decay;
    std::shared_ptr<const Table> table;
  };
  struct Lane
  {
    double centre_hz, bandwidth_hz, sample_rate;
  };
  std::shared_ptr<const Table> makeTable(std::size_t group) const;

  std::uint64_t seed_;
  float floor_gain_ = 0.0f;
  std::vector<Group> groups_;
  std::vector<Lane> lanes_spec_;
  std::vector<unsigned> active_;
  std::vector<char> is_active_;
  std::size_t lanes_ = 0;
};

}  // namespace drum_audio
