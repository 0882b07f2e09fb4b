// Membranes (toms, and the snare with its wires): modal synthesis of an ideal struck circular membrane.
#pragma once

#include "drum_audio/mode_bank.h"
#include "drum_audio/noise_bank.h"
#include "drum_audio/voice.h"
#include "drum_description/kit.h"

#include <array>
#include <vector>

namespace drum_audio
{

// A mode (m nodal diameters, n nodal circles) of an ideal circular membrane fixed at its rim: it rings at
// j_mn / j_01 times the fundamental, where j_mn is the n-th zero of the Bessel function J_m.
struct MembraneMode
{
  int m = 0;
  int n = 0;
  double zero = 0.0;   // j_mn
  double ratio = 0.0;  // j_mn / j_01
};

// The lowest `count` modes, in rising frequency (computed from std::cyl_bessel_j).
std::vector<MembraneMode> membraneModes(std::size_t count);

class ModalVoice : public Voice
{
public:
  static constexpr std::size_t kModes = 16;
  static constexpr std::size_t kShapePoints = 33;

  // voice "membrane" or "snare" (the snare adds its wires: band-passed noise on a NoiseBank lane).
  ModalVoice(const drum_description::SynthParams& params, double sample_rate, ModeBank& modes, NoiseBank& noise);

  void strike(const Strike& strike) override;

  // The modes it plays (frequency in Hz), and the peak of each for a strike (what strike() feeds the bank).
  const std::vector<MembraneMode>& modes() const { return shape_modes_; }
  std::vector<double> frequencies() const;
  void peaks(const Strike& strike, float* out) const;

private:
  drum_description::SynthParams params_;
  ModeBank& bank_;
  std::size_t first_slot_ = 0;
  std::vector<MembraneMode> shape_modes_;
  // How strongly a point force at radius r excites each mode (see membraneShape).
  std::vector<const std::array<float, kShapePoints>*> shape_;
  std::vector<float> scratch_;
  double noise_rms_ = 0.0;  // noise RMS per unit amplitude of a full strike
  NoiseBank& noise_;
  std::size_t lane_ = 0;
};

}  // namespace drum_audio
