// A bank of exponentially decaying resonant modes: the engine under ModalVoice and MetalVoice. DrumSynth
// keeps one bank for the whole kit, so that the hot loop always has several independent oscillators to
// interleave (one recurrence alone would wait on its own latency).
//
// Each mode is a two-pole resonator y[n] = a1*y[n-1] - a2*y[n-2] + x[n]. A drum is one linear system, so a
// new hit adds energy to the modes that are still ringing instead of starting a second copy of the drum:
// overlapping hits add up exactly (no clicks, no voice stealing) and the cost is per drum, not per hit.
// A strike feeds one sample of input per mode, so each mode rises as a sine from the onset sample on and
// the first sample of a hit is already non-zero: its onset is sample-exact.
#pragma once

#include "drum_audio/simd.h"

#include <cstddef>
#include <vector>

namespace drum_audio
{

class ModeBank
{
public:
  // Starts a new voice: its modes get lanes of their own (from a fresh group of eight), so that a voice
  // falling silent frees its groups. Returns the slot its first mode will have.
  std::size_t beginVoice();
  // A mode ringing at `frequency_hz` that falls by 60 dB in `t60_s`. Modes at or above 0.48 of the sample
  // rate would alias and are left out (false). A voice's modes take consecutive slots.
  bool addMode(double frequency_hz, double t60_s, double sample_rate);
  std::size_t slots() const { return groups_.size() * kLanes; }
  double frequency(std::size_t slot) const { return frequency_[slot]; }

  // Strikes the modes in slots first..first+count-1 with the given peak amplitudes. The input enters at
  // the next rendered sample; several strikes before it add up.
  void strike(std::size_t first, const float* peaks, std::size_t count);

  // Adds the next n samples of every mode to acc (lane-wise: the caller sums the lanes).
  void render(std::size_t n, v8f* acc);

  // Silences the groups whose modes all fell below `threshold` (exact zeros, so that a decayed drum costs
  // nothing and the output returns to digital silence). DrumSynth calls it at fixed sample positions.
  void housekeeping(float threshold);

  bool active() const { return !active_.empty(); }
  std::size_t activeGroups() const { return active_.size(); }
  void reset();

private:
  // alignas: without AVX enabled GCC aligns a 32-byte vector to 16 only, but the AVX2 path loads
  // whole aligned vectors.
  struct alignas(32) Group
  {
    v8f a1, a2;    // coefficients
    v8f y1, y2;    // y[n-1], y[n-2]
    v8f in;        // input of the next sample (strikes)
    v8f inv_sin2;  // 1 / sin^2(w): from the state's energy to the squared amplitude
    v8f sin_w;     // input that gives a unit peak
    v8f pad;
  };
  static_assert(sizeof(Group) == 8 * sizeof(v8f) && alignof(Group) == 32, "Group is an aligned block of vectors");

  void activate(unsigned group);

  std::vector<Group> groups_;
  std::vector<double> frequency_;
  std::vector<unsigned> active_;  // indices of the groups that ring, ascending
  std::vector<char> is_active_;
  std::size_t next_slot_ = 0;
  bool pending_ = false;
};

}  // namespace drum_audio
