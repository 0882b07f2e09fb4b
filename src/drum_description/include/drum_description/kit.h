// The drum kit: where each drum is, what it looks like, which stick plays it and how it sounds.
// ROS-free; nodes read the YAML text from the `kit_description` parameter (as robot_state_publisher
// reads `robot_description`) and hand it to Kit::fromString.
#pragma once

#include "drum_description/error.h"

#include <array>
#include <stdexcept>
#include <string>
#include <vector>

namespace drum_description
{

// A problem in a kit file; what() reads "FILE:LINE:COLUMN: message".
using KitError = drum_description::Error<struct KitErrorTag>;

// Parameters of the drum's synthesised voice (drum_audio interprets them).
struct SynthParams
{
  std::string voice;           // membrane | snare | hihat | crash | ride
  double pitch_hz = 0.0;       // fundamental (membranes) or lowest partial (metals)
  double decay_s = 0.0;        // time for the fundamental to fall by 60 dB
  double noise_level = 0.0;    // snare wires / cymbal wash, relative to the tonal part
  double noise_decay_s = 0.0;  // decay of the noise part
  double brightness = 0.5;     // 0..1, how much energy reaches the upper modes at full speed
  double gain = 1.0;           // mix level
  std::string sample;          // optional WAV file that replaces the synthetic voice
};

struct Drum
{
  std::string code;                  // tab row code: SD HH CC RC T1 T2
  std::string name;                  // snare, hihat, ...
  std::string stick;                 // left | right
  std::array<double, 3> position{};  // centre of the playing surface in the base frame (m)
  std::array<double, 3> rpy{};       // orientation of the drum frame; its z axis is the surface normal
  double radius = 0.0;               // playing-surface radius (m)
  double shell_depth = 0.0;          // visual depth of the shell below the surface (m)
  std::array<double, 3> colour{};    // rgb 0..1 of the playing surface
  double restitution = 0.0;          // how much of the normal speed a stick keeps on rebound
  SynthParams synth;
};

class Kit
{
public:
  // `source` names the text in error messages (normally the file path).
  static Kit fromString(const std::string& yaml_text, const std::string& source);
  static Kit fromFile(const std::string& path);

  const std::string& frame() const { return frame_; }
  const std::vector<Drum>& drums() const { return drums_; }
  // nullptr when the kit has no such drum.
  const Drum* find(const std::string& code) const;
  // "SD HH CC RC T1 T2", for error messages.
  std::string codeList() const;

private:
  std::string frame_;
  std::vector<Drum> drums_;
};

}  // namespace drum_description
