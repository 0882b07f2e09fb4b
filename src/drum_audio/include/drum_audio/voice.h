// The sound of one drum of the kit. DrumSynth owns one voice per drum and drives it sample-accurately.
#pragma once

#include "drum_audio/simd.h"
#include "drum_description/error.h"

#include <cstddef>
#include <stdexcept>
#include <string>

namespace drum_audio
{

// A problem with the synth's configuration or one of its files; what() names the file or parameter.
using SynthError = drum_description::Error<struct SynthErrorTag>;

// How one hit drives a voice (DrumSynth derives it from the impact speed and the contact point).
struct Strike
{
  float amplitude = 0.0f;  // linear peak level in the mix, gains included
  float hardness = 0.0f;   // 0..1: how much of the drum's brightness the hit reaches (1 at full speed)
  float radius = 0.0f;     // contact point's distance from the centre, as a fraction of the radius
};

// A synthetic voice keeps its modes in DrumSynth's ModeBank and its noise in the NoiseBank (which render
// the whole kit at once); a voice that renders by itself (a WAV sample) overrides render and the rest.
class Voice
{
public:
  virtual ~Voice() = default;
  // Takes effect at the next rendered sample; strikes before it add up.
  virtual void strike(const Strike& strike) = 0;
  // Adds the next n samples of what the voice renders itself to acc.
  virtual void render(std::size_t /*n*/, v8f* /*acc*/) {}
  virtual bool active() const { return false; }
  virtual void reset() {}
};

}  // namespace drum_audio
