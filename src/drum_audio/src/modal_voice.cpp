#include "drum_audio/modal_voice.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace drum_audio
{

namespace
{

// The first `count` zeros of J_m: each sign change bracketed on a fine grid (x += 0.05 from max(0.5, m)), then
// bisected until the bracket cannot shrink. J_m is evaluated only every kCoarse grid points: consecutive zeros of J_m
// lie more than 3 apart, so a stretch of kCoarse points (1.0) holds at most one, and its ends differ in sign exactly
// when it does; only such a stretch has its grid points evaluated. The zeros are those a scan of every grid point
// finds, to the last bit, from a third of the evaluations (membraneModes(16): 8 ms of each pipeline's load before).
std::vector<double> besselZeros(int m, int count)
{
  constexpr double kStep = 0.05;
  constexpr int kCoarse = 20;
  std::vector<double> zeros;
  double x = std::max(0.5, static_cast<double>(m));
  double fx = std::cyl_bessel_j(m, x);
  while (static_cast<int>(zeros.size()) < count)
  {
    std::array<double, kCoarse + 1> grid;  // the grid points of the stretch, as the scan accumulates them
    grid[0] = x;
    for (int i = 1; i <= kCoarse; ++i)
      grid[i] = grid[i - 1] + kStep;
    const double f_end = std::cyl_bessel_j(m, grid[kCoarse]);
    if ((fx < 0.0) != (f_end < 0.0))
    {
      double lo = grid[0], hi = grid[1], flo = fx;
      for (int i = 1; i <= kCoarse; ++i)
      {
        const double f = i == kCoarse ? f_end : std::cyl_bessel_j(m, grid[i]);
        if ((flo < 0.0) != (f < 0.0))
        {
          lo = grid[i - 1];
          hi = grid[i];
          break;
        }
        flo = f;
      }
      for (int i = 0; i < 60; ++i)
      {
        const double mid = 0.5 * (lo + hi);
        if (mid == lo || mid == hi)
          break;  // no double between them: every further step would leave the bracket as it is
        const double fm = std::cyl_bessel_j(m, mid);
        if ((fm < 0.0) == (flo < 0.0))
        {
          lo = mid;
          flo = fm;
        }
        else
        {
          hi = mid;
        }
      }
      zeros.push_back(0.5 * (lo + hi));
    }
    x = grid[kCoarse];
    fx = f_end;
  }
  return zeros;
}

// Share of each mode's excitation that does not depend on where the head is struck: real heads are not
// ideal (tension, air loading), so no mode vanishes entirely at its nodal lines.
constexpr double kShapeFloor = 0.15;
// How fast the upper modes die compared with the fundamental: t60 ~ ratio^-kDecayExponent.
constexpr double kDecayExponent = 0.8;

}  // namespace

std::vector<MembraneMode> membraneModes(std::size_t count)
{
  std::vector<MembraneMode> modes;
  // Enough candidates that the lowest `count` are all among them.
  const int max_m = static_cast<int>(count) + 2, max_n = static_cast<int>(count) / 3 + 3;
  const double j01 = besselZeros(0, 1)[0];
  for (int m = 0; m < max_m; ++m)
  {
    const std::vector<double> zeros = besselZeros(m, max_n);
    for (int n = 1; n <= max_n; ++n)
      modes.push_back({ m, n, zeros[n - 1], zeros[n - 1] / j01 });
  }
  std::sort(modes.begin(), modes.end(), [](const MembraneMode& a, const MembraneMode& b) { return a.ratio < b.ratio; });
  modes.resize(std::min(count, modes.size()));
  return modes;
}

namespace
{

struct MembraneTables
{
  std::vector<MembraneMode> modes;
  // Per mode, on kShapePoints radii 0..1: kShapeFloor + (1 - kShapeFloor) |J_m(j_mn r)| / max |J_m|.
  std::vector<std::array<float, ModalVoice::kShapePoints>> shapes;
};

// The same for every membrane, so computed once.
const MembraneTables& membraneTables()
{
  static const MembraneTables tables = [] {
    MembraneTables t;
    t.modes = membraneModes(ModalVoice::kModes);
    constexpr std::size_t points = ModalVoice::kShapePoints;
    for (const MembraneMode& mode : t.modes)
    {
      std::array<double, points> raw{};
      for (std::size_t i = 0; i < points; ++i)
        raw[i] = std::fabs(std::cyl_bessel_j(mode.m, mode.zero * static_cast<double>(i) / (points - 1)));
      // Between the grid's points the peak of J_m is a little higher; a finer search keeps the maximum at 1.
      double peak = 0.0;
      for (int i = 0; i <= 400; ++i)
        peak = std::max(peak, std::fabs(std::cyl_bessel_j(mode.m, mode.zero * i / 400.0)));
      std::array<float, points> s{};
      for (std::size_t i = 0; i < points; ++i)
        s[i] = static_cast<float>(kShapeFloor + (1.0 - kShapeFloor) * raw[i] / peak);
      t.shapes.push_back(s);
    }
    return t;
  }();
  return tables;
}

}  // namespace

ModalVoice::ModalVoice(const drum_description::SynthParams& params, double sample_rate, ModeBank& modes,
                       NoiseBank& noise)
  : params_(params)
  , bank_(modes)
  , noise_(noise)
{
  if (!(params.pitch_hz > 0.0) || !(params.decay_s > 0.0))
    throw SynthError("membrane voice: pitch_hz and decay_s must be positive");
  const MembraneTables& tables = membraneTables();
  first_slot_ = bank_.beginVoice();
  for (std::size_t k = 0; k < tables.modes.size(); ++k)
  {
    const MembraneMode& mode = tables.modes[k];
    if (!bank_.addMode(params.pitch_hz * mode.ratio, params.decay_s * std::pow(mode.ratio, -kDecayExponent),
                       sample_rate))
      break;
    shape_modes_.push_back(mode);
    shape_.push_back(&tables.shapes[k]);
  }
  scratch_.assign(shape_modes_.size(), 0.0f);

  // The tonal part's RMS at the onset of a full strike at the centre (it sums to a peak of 1).
  peaks(Strike{ 1.0f, 1.0f, 0.0f }, scratch_.data());
  double energy = 0.0;
  for (float p : scratch_)
    energy += 0.5 * p * p;
  // noise_level is relative to the tonal part: the RMS of the noise at the onset of a full strike is
  // noise_level times the RMS of the modes.
  noise_rms_ = params.noise_level * std::sqrt(energy);
  const bool wires = params.voice == "snare";
  // The snare's wires buzz in a wide band a few kHz up; on a tom, the same lane is the stick's click.
  lane_ = wires ? noise.addLane(4000.0, 5000.0, params.noise_decay_s, sample_rate)
                : noise.addLane(1500.0, 3000.0, params.noise_decay_s, sample_rate);
}

void ModalVoice::peaks(const Strike& strike, float* out) const
{
  // Harder strikes excite more high modes: each mode's peak rolls off above a cutoff that rises with the
  // hardness of the hit, as far up as the drum's brightness lets it.
  const double cutoff = 1.0 + 7.0 * params_.brightness * strike.hardness;
  const double full_cutoff = 1.0 + 7.0 * params_.brightness;
  const double r = std::clamp(static_cast<double>(strike.radius), 0.0, 1.0) * (kShapePoints - 1);
  const std::size_t i0 = std::min(static_cast<std::size_t>(r), kShapePoints - 2);
  const double frac = r - static_cast<double>(i0);
  // Where the head is struck changes which modes sound, not how loud the drum is: the peaks are scaled
  // so that a full strike anywhere sums to a peak of 1 (times the strike's amplitude).
  double full = 0.0;
  for (std::size_t k = 0; k < shape_modes_.size(); ++k)
  {
    const auto& table = *shape_[k];
    const double shape = table[i0] + frac * (table[i0 + 1] - table[i0]);
    const double q = shape_modes_[k].ratio / cutoff, q_full = shape_modes_[k].ratio / full_cutoff;
    out[k] = static_cast<float>(shape / (1.0 + q * q));
    full += shape / (1.0 + q_full * q_full);
  }
  const double scale = strike.amplitude / full;
  for (std::size_t k = 0; k < shape_modes_.size(); ++k)
    out[k] = static_cast<float>(out[k] * scale);
}

std::vector<double> ModalVoice::frequencies() const
{
  std::vector<double> f;
  for (const MembraneMode& mode : shape_modes_)
    f.push_back(params_.pitch_hz * mode.ratio);
  return f;
}

void ModalVoice::strike(const Strike& strike)
{
  peaks(strike, scratch_.data());
  bank_.strike(first_slot_, scratch_.data(), scratch_.size());
  noise_.excite(lane_, static_cast<float>(strike.amplitude * noise_rms_ * (0.5 + 0.5 * strike.hardness)));
}

}  // namespace drum_audio
