#include "drum_audio/drum_synth.h"

#include "drum_audio/metal_voice.h"
#include "drum_audio/modal_voice.h"
#include "drum_audio/sample_voice.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace drum_audio
{

namespace
{

std::string resolve(const std::string& path, const std::string& dir)
{
  if (path.empty() || path[0] == '/' || dir.empty())
    return path;
  return dir.back() == '/' ? dir + path : dir + "/" + path;
}

}  // namespace

DrumSynth::DrumSynth(const drum_description::Kit& kit, const SynthConfig& config)
  : config_(config)
  , drums_(kit.drums())
  , noise_(config.seed)
  , limiter_(static_cast<float>(config.limiter_threshold), config.limiter_release_s, config.sample_rate)
  , threshold_(static_cast<float>(std::pow(10.0, config.silence_db / 20.0)))
{
  config_.validate("synth configuration");
  // The background noise floor, as in the original, which mixed white noise under the drums.
  noise_.setFloor(config.noise_level);
  for (const auto& d : drums_)
  {
    const auto& s = d.synth;
    try
    {
      if (!s.sample.empty())
      {
        voices_.push_back(
            std::make_unique<SampleVoice>(SampleVoice::load(resolve(s.sample, config.sample_dir), config.sample_rate)));
        rendering_.push_back(voices_.back().get());
      }
      else if (s.voice == "membrane" || s.voice == "snare")
        voices_.push_back(std::make_unique<ModalVoice>(s, config.sample_rate, modes_, noise_));
      else
        voices_.push_back(std::make_unique<MetalVoice>(s, config.sample_rate, modes_, noise_));
    }
    catch (const SynthError& e)
    {
      throw SynthError("drum " + d.code + ": " + e.what());
    }
  }
  noise_.prepare();
  pending_.reserve(1024);
}

DrumSynth::~DrumSynth() = default;

std::size_t DrumSynth::drumIndex(const std::string& code) const
{
  for (std::size_t i = 0; i < drums_.size(); ++i)
    if (drums_[i].code == code)
      return i;
  return kNoDrum;
}

double DrumSynth::radiusFraction(std::size_t drum, double x, double y) const
{
  const double r = std::hypot(x, y) / drums_[drum].radius;
  return std::isfinite(r) ? std::min(r, 1.0) : 0.0;
}

Strike DrumSynth::strikeOf(std::size_t drum, double speed, double radius) const
{
  const double ratio = std::max(speed, 0.0) / config_.reference_speed;
  Strike s;
  s.amplitude = static_cast<float>(std::min(std::pow(ratio, config_.loudness_exponent), config_.max_level) *
                                   drums_[drum].synth.gain * config_.master_gain);
  // Perceived brightness grows quickly at first, then saturates at the reference speed.
  s.hardness = static_cast<float>(std::sqrt(std::min(ratio, 1.0)));
  s.radius = static_cast<float>(std::clamp(radius, 0.0, 1.0));
  return s;
}

bool DrumSynth::addHit(const Hit& hit)
{
  if (hit.sample < position_ || hit.drum >= drums_.size() || !std::isfinite(hit.speed) || !std::isfinite(hit.radius))
    return false;
  if (hit.speed <= 0.0)
    return true;
  if (head_ == pending_.size())
  {
    pending_.clear();
    head_ = 0;
  }
  const auto at = std::upper_bound(pending_.begin() + static_cast<long>(head_), pending_.end(), hit.sample,
                                   [](std::uint64_t s, const Hit& h) { return s < h.sample; });
  pending_.insert(at, hit);
  return true;
}

void DrumSynth::reset(std::uint64_t position)
{
  for (auto& v : voices_)
    v->reset();
  modes_.reset();
  noise_.reset();
  limiter_.reset();
  pending_.clear();
  head_ = 0;
  position_ = position;
  last_housekeeping_ = std::numeric_limits<std::uint64_t>::max();
}

void DrumSynth::startTrial(std::uint64_t position)
{
  reset(position);
  origin_ = position;
}

bool DrumSynth::silent() const
{
  if (!limiter_.idle() || noise_.active() || noise_.floorOn() || modes_.active())
    return false;
  for (const Voice* v : rendering_)
    if (v->active())
      return false;
  return true;
}

void DrumSynth::housekeeping()
{
  modes_.housekeeping(threshold_);
  noise_.housekeeping(threshold_);
}

namespace
{

// out[i] += sumLanes(acc[i]). Eight samples at a time, as horizontal adds over pairs of samples: every
// sample still gets ((v0+v1)+(v2+v3)) + ((v4+v5)+(v6+v7)), the same additions in the same order as
// sumLanes (a + b and b + a round alike), so the same bits as the scalar tail. Returns the block's peak.
inline __attribute__((always_inline)) v8f hadd(v8f a, v8f b)
{
  const v8i even = { 0, 2, 8, 10, 4, 6, 12, 14 }, odd = { 1, 3, 9, 11, 5, 7, 13, 15 };
  return __builtin_shuffle(a, b, even) + __builtin_shuffle(a, b, odd);
}

__attribute__((target_clones("avx2", "default"))) float reduceLanes(const v8f* acc, std::size_t n, float* out)
{
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8)
  {
    // Per sample s: [s01 s23 | s45 s67] pairs, then [s0123 | s4567], then the halves' sum.
    const v8f p01 = hadd(acc[i], acc[i + 1]), p23 = hadd(acc[i + 2], acc[i + 3]);
    const v8f p45 = hadd(acc[i + 4], acc[i + 5]), p67 = hadd(acc[i + 6], acc[i + 7]);
    const v8f q0 = hadd(p01, p23), q1 = hadd(p45, p67);  // samples 0..3 and 4..7: [lo x4 | hi x4]
    const v8i low = { 0, 1, 2, 3, 8, 9, 10, 11 }, high = { 4, 5, 6, 7, 12, 13, 14, 15 };
    const v8f sum = __builtin_shuffle(q0, q1, low) + __builtin_shuffle(q0, q1, high);
    v8f o;
    __builtin_memcpy(&o, out + i, sizeof o);
    o = sum + o;
    __builtin_memcpy(out + i, &o, sizeof o);
  }
  for (; i < n; ++i)
    out[i] = sumLanes(acc[i]) + out[i];
  // Eight running maxima, so that no sample waits for the one before.
  v8f peak = splat(0.0f);
  const v8u abs_mask = v8u{} + 0x7fffffffu;
  for (i = 0; i + 8 <= n; i += 8)
  {
    v8u bits;
    __builtin_memcpy(&bits, out + i, sizeof bits);
    bits &= abs_mask;
    v8f mag;
    __builtin_memcpy(&mag, &bits, sizeof mag);
    peak = peak > mag ? peak : mag;
  }
  float p = 0.0f;
  for (int k = 0; k < kLanes; ++k)
    p = std::max(p, peak[k]);
  for (; i < n; ++i)
    p = std::max(p, std::fabs(out[i]));
  return p;
}

}  // namespace

void DrumSynth::finish(std::size_t n, float* out)
{
  std::memset(out, 0, n * sizeof(float));
  noise_.renderFloor(position_ - origin_, n, out);
  const float peak = reduceLanes(acc_, n, out);
  // Below the threshold, with no gain reduction under way, the limiter is exactly the identity.
  if (limiter_.idle() && !(peak > static_cast<float>(config_.limiter_threshold)))
  {
    limiter_.notePeak(peak);
    return;
  }
  // A local copy: out could alias the limiter's state as far as the compiler knows.
  Limiter limiter = limiter_;
  for (std::size_t i = 0; i < n; ++i)
    out[i] = limiter.process(out[i]);
  limiter_ = limiter;
}

void DrumSynth::render(float* out, std::size_t n)
{
  while (n > 0)
  {
    if ((position_ - origin_) % kBlock == 0 && position_ != last_housekeeping_)
    {
      housekeeping();
      last_housekeeping_ = position_;
    }
    while (head_ < pending_.size() && pending_[head_].sample == position_)
    {
      const Hit& h = pending_[head_++];
      voices_[h.drum]->strike(strikeOf(h.drum, h.speed, h.radius));
    }
    std::size_t len = std::min<std::size_t>(n, kBlock - (position_ - origin_) % kBlock);
    if (head_ < pending_.size())
      len = std::min<std::uint64_t>(len, pending_[head_].sample - position_);

    if (silent())
    {
      std::memset(out, 0, len * sizeof(float));
    }
    else
    {
      for (std::size_t i = 0; i < len; ++i)
        acc_[i] = splat(0.0f);
      for (Voice* v : rendering_)
        v->render(len, acc_);
      modes_.render(len, acc_);
      noise_.render(position_ - origin_, len, acc_);
      finish(len, out);
    }
    out += len;
    n -= len;
    position_ += len;
  }
}

}  // namespace drum_audio
