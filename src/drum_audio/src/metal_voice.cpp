#include "drum_audio/metal_voice.h"

#include <algorithm>
#include <cmath>

namespace drum_audio
{

namespace
{

// What makes a hi-hat a hi-hat and a crash a crash, beyond the kit's pitch and decay.
struct Character
{
  int clusters;  // clusters of partials between low_ratio*pitch and top_hz
  double low_ratio;
  double top_hz;
  double centre_hz;  // where the partials are strongest (a bump in log frequency)
  double width_octaves;
  double decay_exponent;  // t60 ~ (pitch / f)^decay_exponent: small = the highs ring as long as the lows
  double noise_hz;        // centre and width of the wash
  double noise_width_hz;
  int pings;  // single strong partials at the bottom, with the full decay (the ride's ping)
  double ping_weight;
};

Character characterOf(const std::string& voice)
{
  if (voice == "hihat")  // short and high; the noise does most of the work
    return { 8, 1.0, 16000.0, 8000.0, 1.4, 0.25, 9000.0, 8000.0, 0, 0.0 };
  if (voice == "crash")  // long and bright: a wide spread, highs that decay almost as slowly as lows
    return { 10, 1.0, 14000.0, 4000.0, 1.8, 0.15, 6000.0, 9000.0, 0, 0.0 };
  if (voice == "ride")  // a clear ping over a quieter wash that dies faster above
    return { 7, 1.45, 12000.0, 3000.0, 1.4, 0.5, 6500.0, 6000.0, 2, 2.5 };
  throw SynthError("metal voice: unknown voice '" + voice + "' (hihat crash ride)");
}

double frac(double x)
{
  return x - std::floor(x);
}

// Beating partners around each cluster centre: the shimmer of a cymbal comes from nearly coincident modes.
constexpr double kDetune[3] = { 0.0, 0.0087, -0.0123 };
// The ride's ping partials, above its pitch (an inharmonic pair a bell would have).
constexpr double kPingRatio[2] = { 1.0, 2.76 };

}  // namespace

std::vector<MetalVoice::Partial> MetalVoice::partialsOf(const drum_description::SynthParams& params, double sample_rate)
{
  const Character c = characterOf(params.voice);
  std::vector<Partial> out;
  for (int p = 0; p < c.pings; ++p)
    out.push_back({ params.pitch_hz * kPingRatio[p], params.decay_s, c.ping_weight, true });
  const double low = params.pitch_hz * c.low_ratio;
  const double top = std::max(std::min(c.top_hz, 0.45 * sample_rate), low * 1.5);
  for (int j = 0; j < c.clusters; ++j)
  {
    // Geometric spacing, jittered by the golden ratio's fractions so that no two clusters are harmonic.
    const double position = c.clusters > 1 ? static_cast<double>(j) / (c.clusters - 1) : 0.0;
    const double centre = low * std::pow(top / low, position) * (1.0 + 0.08 * (frac(j * 0.6180339887) - 0.5));
    const double octaves = std::log2(centre / c.centre_hz) / c.width_octaves;
    const double envelope = std::exp(-0.5 * octaves * octaves);
    for (int d = 0; d < 3; ++d)
    {
      const double f = centre * (1.0 + kDetune[d]);
      // An irregular but fixed spread of strengths within a cluster.
      const double spread = 0.6 + 0.4 * frac((3 * j + d + 1) * 0.7548776662);
      out.push_back({ f, params.decay_s * std::pow(params.pitch_hz / f, c.decay_exponent), envelope * spread, false });
    }
  }
  out.erase(
      std::remove_if(out.begin(), out.end(), [&](const Partial& p) { return p.frequency_hz >= 0.48 * sample_rate; }),
      out.end());
  return out;
}

MetalVoice::MetalVoice(const drum_description::SynthParams& params, double sample_rate, ModeBank& modes,
                       NoiseBank& noise)
  : params_(params)
  , bank_(modes)
  , noise_(noise)
{
  if (!(params.pitch_hz > 0.0) || !(params.decay_s > 0.0))
    throw SynthError("metal voice: pitch_hz and decay_s must be positive");
  const Character c = characterOf(params.voice);
  first_slot_ = bank_.beginVoice();
  for (const Partial& p : partialsOf(params, sample_rate))
    if (bank_.addMode(p.frequency_hz, p.t60_s, sample_rate))
      partials_.push_back(p);
  scratch_.assign(partials_.size(), 0.0f);
  peaks(Strike{ 1.0f, 1.0f, 0.0f }, scratch_.data());
  double energy = 0.0;
  for (float p : scratch_)
    energy += 0.5 * p * p;
  noise_rms_ = params.noise_level * std::sqrt(energy);
  lane_ = noise.addLane(c.noise_hz, c.noise_width_hz, params.noise_decay_s, sample_rate);
}

void MetalVoice::peaks(const Strike& strike, float* out) const
{
  // Soft strikes are dark: the cutoff above which partials roll off climbs with hardness, up to
  // 7 octaves over the pitch for a fully bright cymbal.
  const double cutoff = params_.pitch_hz * std::exp2(1.5 + 5.5 * params_.brightness * strike.hardness);
  const double full_cutoff = params_.pitch_hz * std::exp2(1.5 + 5.5 * params_.brightness);
  const double r = std::clamp(static_cast<double>(strike.radius), 0.0, 1.0);
  // Near the bell the ping speaks; towards the edge, the wash.
  const double ping_gain = 1.3 - 0.6 * r, wash_gain = 0.7 + 0.6 * r;
  // As on a membrane, the place changes the timbre, not the level: a full strike sums to a peak of 1.
  double full = 0.0;
  for (std::size_t k = 0; k < partials_.size(); ++k)
  {
    const double f = partials_[k].frequency_hz;
    const double weight = partials_[k].weight * (partials_[k].ping ? ping_gain : wash_gain);
    out[k] = static_cast<float>(weight / (1.0 + (f / cutoff) * (f / cutoff)));
    full += weight / (1.0 + (f / full_cutoff) * (f / full_cutoff));
  }
  const double scale = strike.amplitude / full;
  for (std::size_t k = 0; k < partials_.size(); ++k)
    out[k] = static_cast<float>(out[k] * scale);
}

void MetalVoice::strike(const Strike& strike)
{
  peaks(strike, scratch_.data());
  bank_.strike(first_slot_, scratch_.data(), scratch_.size());
  const double r = std::clamp(static_cast<double>(strike.radius), 0.0, 1.0);
  noise_.excite(lane_,
                static_cast<float>(strike.amplitude * noise_rms_ * (0.25 + 0.75 * strike.hardness) * (0.8 + 0.4 * r)));
}

}  // namespace drum_audio
