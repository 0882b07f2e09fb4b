// A user's own recording of a drum (kit.yaml `sample:`), played once per hit and scaled by the impact
// speed. Overlapping hits each play their own copy, as a real drum's ringing adds up.
#pragma once

#include "drum_audio/voice.h"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace drum_audio
{

class SampleVoice : public Voice
{
public:
  // More simultaneous copies than this and the oldest fades out over kFadeSamples.
  static constexpr std::size_t kPolyphony = 16;
  static constexpr std::size_t kSlots = 2 * kPolyphony;
  static constexpr std::uint32_t kFadeSamples = 128;

  // `samples` at the synth's sample rate (see load()).
  explicit SampleVoice(std::vector<float> samples);
  // Reads the WAV file and resamples it to `sample_rate` when its own rate differs. Throws SynthError.
  static SampleVoice load(const std::string& path, std::uint32_t sample_rate);

  void strike(const Strike& strike) override;
  void render(std::size_t n, v8f* acc) override;
  bool active() const override { return live_ > 0; }
  void reset() override;

  const std::vector<float>& samples() const { return samples_; }

private:
  struct Copy
  {
    std::uint64_t start = 0;   // strike counter, to find the oldest
    std::size_t position = 0;  // next sample of the recording
    float gain = 0.0f;
    std::uint32_t fade = 0;  // samples left of its fade-out, when fading
    bool fading = false;
    bool live = false;
  };
  std::vector<float> samples_;
  std::array<Copy, kSlots> copies_{};
  std::size_t live_ = 0;  // slots in use (playing or fading)
  std::uint64_t strikes_ = 0;
};

}  // namespace drum_audio
