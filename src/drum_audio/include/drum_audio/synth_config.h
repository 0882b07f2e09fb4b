// The synth's own parameters (the kit's drums bring theirs). config/synth.yaml documents every field and
// holds the defaults below; the node reads them as private parameters, synth_score from the file.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace drum_audio
{

struct SynthConfig
{
  std::uint32_t sample_rate = 44100;
  double noise_level = 0.003;
  std::uint64_t seed = 0;
  double reference_speed = 0.5;
  double loudness_exponent = 1.0;
  double max_level = 2.0;
  double master_gain = 0.4;
  double limiter_threshold = 0.98;
  double limiter_release_s = 0.08;
  double strike_radius = 0.5;  // drum_motion's MotionPrimitives::Options::contact_offset
  double silence_db = -120.0;
  std::string sample_dir;

  // The names of every field, as in synth.yaml and the node's private parameters.
  static const std::vector<std::string>& keys();

  // Throws SynthError naming `source` and the field.
  static SynthConfig fromYaml(const std::string& text, const std::string& source);
  static SynthConfig fromFile(const std::string& path);
  // Throws SynthError naming the first field out of range.
  void validate(const std::string& source) const;
};

}  // namespace drum_audio
