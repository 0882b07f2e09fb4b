// Metals (hi-hat, crash, ride): clusters of inharmonic partials plus band-passed noise (the wash).
#pragma once

#include "drum_audio/mode_bank.h"
#include "drum_audio/noise_bank.h"
#include "drum_audio/voice.h"
#include "drum_description/kit.h"

#include <vector>

namespace drum_audio
{

class MetalVoice : public Voice
{
public:
  struct Partial
  {
    double frequency_hz;
    double t60_s;
    double weight;  // relative peak of a full strike, before brightness
    bool ping;      // one of the ride's clear, long ringing partials
  };

  // voice "hihat", "crash" or "ride".
  MetalVoice(const drum_description::SynthParams& params, double sample_rate, ModeBank& modes, NoiseBank& noise);

  // The partials a voice of these parameters has (those above 0.48 of the sample rate are left out).
  static std::vector<Partial> partialsOf(const drum_description::SynthParams& params, double sample_rate);

  void strike(const Strike& strike) override;

  const std::vector<Partial>& partials() const { return partials_; }
  void peaks(const Strike& strike, float* out) const;

private:
  drum_description::SynthParams params_;
  std::vector<Partial> partials_;
  ModeBank& bank_;
  std::size_t first_slot_ = 0;
  std::vector<float> scratch_;
  double noise_rms_ = 0.0;
  NoiseBank& noise_;
  std::size_t lane_ = 0;
};

}  // namespace drum_audio
