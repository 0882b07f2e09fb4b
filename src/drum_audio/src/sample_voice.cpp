#include "drum_audio/sample_voice.h"

#include "drum_audio/wav_io.h"

#include <algorithm>

namespace drum_audio
{

SampleVoice::SampleVoice(std::vector<float> samples) : samples_(std::move(samples)) {}

SampleVoice SampleVoice::load(const std::string& path, std::uint32_t sample_rate)
{
  WavData wav = readWav(path);
  return SampleVoice(resample(wav.samples, wav.sample_rate, sample_rate));
}

void SampleVoice::strike(const Strike& strike)
{
  if (!(strike.amplitude > 0.0f))
    return;
  std::size_t playing = 0, free_slot = kSlots, oldest = kSlots, oldest_fading = kSlots;
  for (std::size_t i = 0; i < kSlots; ++i)
  {
    const Copy& c = copies_[i];
    if (!c.live)
    {
      if (free_slot == kSlots)
        free_slot = i;
      continue;
    }
    if (!c.fading)
    {
      ++playing;
      if (oldest == kSlots || c.start < copies_[oldest].start)
        oldest = i;
    }
    else if (oldest_fading == kSlots || c.start < copies_[oldest_fading].start)
    {
      oldest_fading = i;
    }
  }
  if (playing >= kPolyphony)
  {
    copies_[oldest].fading = true;
    copies_[oldest].fade = kFadeSamples;
  }
  if (free_slot == kSlots)
  {
    // Every slot is busy even with fades: the oldest fading copy is cut (only under absurd hit rates).
    free_slot = oldest_fading != kSlots ? oldest_fading : oldest;
    --live_;
  }
  copies_[free_slot] = Copy{ strikes_++, 0, strike.amplitude, 0, false, true };
  ++live_;
}

void SampleVoice::render(std::size_t n, v8f* acc)
{
  if (live_ == 0)
    return;
  for (Copy& c : copies_)
  {
    if (!c.live)
      continue;
    std::size_t count = std::min(n, samples_.size() - c.position);
    if (c.fading)
      count = std::min<std::size_t>(count, c.fade);
    const float* src = samples_.data() + c.position;
    if (!c.fading)
    {
      for (std::size_t i = 0; i < count; ++i)
        acc[i][0] += src[i] * c.gain;
    }
    else
    {
      for (std::size_t i = 0; i < count; ++i)
        acc[i][0] += src[i] * (c.gain * static_cast<float>(c.fade - i) / static_cast<float>(kFadeSamples));
      c.fade -= static_cast<std::uint32_t>(count);
    }
    c.position += count;
    if (c.position >= samples_.size() || (c.fading && c.fade == 0))
    {
      c.live = false;
      --live_;
    }
  }
}

void SampleVoice::reset()
{
  for (Copy& c : copies_)
    c.live = false;
  live_ = 0;
}

}  // namespace drum_audio
