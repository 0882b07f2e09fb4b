#include "drum_audio/noise_bank.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <string>

namespace drum_audio
{

namespace
{

std::uint64_t splitmix64(std::uint64_t x)
{
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

// Wellons' lowbias32: a well-mixed 32-bit hash.
inline std::uint32_t lowbias32(std::uint32_t h)
{
  h ^= h >> 16;
  h *= 0x7feb352du;
  h ^= h >> 15;
  h *= 0x846ca68bu;
  h ^= h >> 16;
  return h;
}

constexpr float kToUnit = 1.0f / 2147483648.0f;  // int32 -> [-1, 1)

__attribute__((target_clones("avx2", "default"))) void runGroup(v8f* env_decay, const v8f* table, std::size_t mask,
                                                                std::size_t index, std::size_t n, v8f* acc)
{
  v8f env = env_decay[0];
  const v8f decay = env_decay[1];
  for (std::size_t i = 0; i < n; ++i)
  {
    acc[i] = acc[i] + table[(index + i) & mask] * env;
    env = env * decay;
  }
  env_decay[0] = env;
}

__attribute__((target_clones("avx2", "default"))) void runFloor(std::uint32_t key, std::uint32_t first, float gain,
                                                                std::size_t n, float* out)
{
  const v8u step = v8u{ 0, 1, 2, 3, 4, 5, 6, 7 } * 0x9e3779b1u;
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8)
  {
    v8u h = (v8u{} + (key + (first + static_cast<std::uint32_t>(i)) * 0x9e3779b1u)) + step;
    h ^= h >> 16;
    h *= 0x7feb352du;
    h ^= h >> 15;
    h *= 0x846ca68bu;
    h ^= h >> 16;
    v8i s;
    __builtin_memcpy(&s, &h, sizeof s);
    const v8f x = __builtin_convertvector(s, v8f) * kToUnit * gain;
    for (int k = 0; k < 8; ++k)
      out[i + k] = out[i + k] + x[k];
  }
  for (; i < n; ++i)
  {
    const std::uint32_t h = lowbias32(key + (first + static_cast<std::uint32_t>(i)) * 0x9e3779b1u);
    out[i] = out[i] + static_cast<float>(static_cast<std::int32_t>(h)) * kToUnit * gain;
  }
}

}  // namespace

float NoiseBank::floorNoise(std::uint64_t sample) const
{
  const auto key = static_cast<std::uint32_t>(splitmix64(seed_));
  const std::uint32_t h = lowbias32(key + static_cast<std::uint32_t>(sample) * 0x9e3779b1u);
  return static_cast<float>(static_cast<std::int32_t>(h)) * kToUnit;
}

void NoiseBank::renderFloor(std::uint64_t first_sample, std::size_t n, float* out) const
{
  // The index wraps after 2^32 samples (27 hours at 44.1 kHz): the floor repeats, nothing else happens.
  if (floor_gain_ > 0.0f)
    runFloor(static_cast<std::uint32_t>(splitmix64(seed_)), static_cast<std::uint32_t>(first_sample), floor_gain_, n,
             out);
}

std::size_t NoiseBank::addLane(double centre_hz, double bandwidth_hz, double decay_s, double sample_rate)
{
  const std::size_t lane = lanes_ % kLanes;
  if (lane == 0)
  {
    groups_.push_back(Group{});
    Group& g = groups_.back();
    g.env = splat(0.0f);
    g.decay = splat(1.0f);
    is_active_.push_back(0);
    active_.reserve(groups_.size());
  }
  groups_.back().decay[lane] = static_cast<float>(std::pow(10.0, -3.0 / (std::max(decay_s, 0.005) * sample_rate)));
  lanes_spec_.push_back({ centre_hz, bandwidth_hz, sample_rate });
  return lanes_++;
}

std::shared_ptr<const NoiseBank::Table> NoiseBank::makeTable(std::size_t group) const
{
  // Each lane: its white noise over one period, from its own seed, through y = a1 y1 - a2 y2 + x - x1 (white lanes
  // take x as it is), scaled to an RMS of 1. The filter starts from the state the end of the period leaves (a warm-up
  // over its last stretch, long enough for it to forget where it began): the table is the filter's periodic steady
  // state and loops without a seam. The lanes run side by side, one sample of each at a time: one lane's filter
  // waits on its own last output at every sample, so lane after lane took 14 ms of each pipeline's load, most of it
  // waiting. Two passes over the period (its energy, then the table) keep no buffer of the outputs.
  struct Filter
  {
    std::uint32_t key = 0;
    // y = a1 y1 - a2 y2 + x - c x1; a white lane's a1 = a2 = c = 0 gives x to the last bit (products with 0 are 0,
    // and 1 * x1 is x1).
    double a1 = 0.0, a2 = 0.0, c = 0.0, y1 = 0.0, y2 = 0.0;
    double x(std::size_t i) const
    {
      return static_cast<std::int32_t>(lowbias32(key + static_cast<std::uint32_t>(i) * 0x9e3779b1u)) *
             (1.0 / 2147483648.0);
    }
    double step(double x, double x1)
    {
      const double v = a1 * y1 - a2 * y2 + x - c * x1;
      y2 = y1;
      y1 = v;
      return v;
    }
  };
  const std::size_t first = group * kLanes;
  const std::size_t lanes = std::min<std::size_t>(kLanes, lanes_spec_.size() - first);
  std::array<Filter, kLanes> filters{};
  for (std::size_t lane = 0; lane < lanes; ++lane)
  {
    const Lane& spec = lanes_spec_[first + lane];
    Filter& f = filters[lane];
    f.key = static_cast<std::uint32_t>(splitmix64(seed_ * 0x100000001b3ull + 1 + first + lane));
    if (!(spec.centre_hz > 0.0))
      continue;
    const double nyquist = 0.5 * spec.sample_rate;
    const double fc = std::clamp(spec.centre_hz, 20.0, 0.95 * nyquist);
    const double r = std::exp(-M_PI * std::clamp(spec.bandwidth_hz, 10.0, nyquist) / spec.sample_rate);
    const double w = 2.0 * M_PI * fc / spec.sample_rate;
    f.a1 = 2.0 * r * std::cos(w);
    f.a2 = r * r;
    f.c = 1.0;
    const std::size_t warm = std::min<std::size_t>(kPeriod, static_cast<std::size_t>(std::ceil(40.0 / -std::log(r))));
    for (std::size_t i = kPeriod - warm; i < kPeriod; ++i)
      f.step(f.x(i), f.x((i + kPeriod - 1) & (kPeriod - 1)));
  }
  const std::array<Filter, kLanes> warmed = filters;
  // x1: each lane's noise one sample before; at sample 0, the period's last.
  const auto run = [&](const auto& take) {
    std::array<Filter, kLanes> f = warmed;
    std::array<double, kLanes> x1;
    for (std::size_t lane = 0; lane < lanes; ++lane)
      x1[lane] = f[lane].x(kPeriod - 1);
    for (std::size_t i = 0; i < kPeriod; ++i)
      for (std::size_t lane = 0; lane < lanes; ++lane)
      {
        const double x = f[lane].x(i);
        take(i, lane, f[lane].step(x, x1[lane]));
        x1[lane] = x;
      }
  };
  std::array<double, kLanes> energy{};
  run([&](std::size_t, std::size_t lane, double y) { energy[lane] += y * y; });
  std::array<double, kLanes> gain{};
  for (std::size_t lane = 0; lane < lanes; ++lane)
    gain[lane] = 1.0 / std::sqrt(energy[lane] / kPeriod);
  auto table = std::make_shared<Table>(kPeriod, Row{ splat(0.0f) });  // a group's unused lanes stay silent
  run([&](std::size_t i, std::size_t lane, double y) { (*table)[i].v[lane] = static_cast<float>(y * gain[lane]); });
  return table;
}

void NoiseBank::prepare()
{
  // Tables are large (8 MB a group) and the same for every synth of one seed and kit: a process-wide cache
  // that keeps each only while some bank uses it.
  static std::mutex mutex;
  static std::map<std::string, std::weak_ptr<const Table>> cache;
  for (std::size_t group = 0; group < groups_.size(); ++group)
  {
    if (groups_[group].table)
      continue;
    std::string key = std::to_string(seed_) + "/" + std::to_string(group);
    for (std::size_t i = group * kLanes; i < std::min(lanes_spec_.size(), (group + 1) * kLanes); ++i)
    {
      char buf[128];
      std::snprintf(buf, sizeof buf, "/%.17g,%.17g,%.17g", lanes_spec_[i].centre_hz, lanes_spec_[i].bandwidth_hz,
                    lanes_spec_[i].sample_rate);
      key += buf;
    }
    std::lock_guard<std::mutex> lock(mutex);
    auto table = cache[key].lock();
    if (!table)
    {
      table = makeTable(group);
      cache[key] = table;
    }
    groups_[group].table = table;
  }
}

void NoiseBank::excite(std::size_t lane, float rms)
{
  if (!(rms > 0.0f))
    return;
  const auto group = static_cast<unsigned>(lane / kLanes);
  groups_[group].env[lane % kLanes] += rms;
  if (!is_active_[group])
  {
    is_active_[group] = 1;
    active_.insert(std::upper_bound(active_.begin(), active_.end(), group), group);
  }
}

void NoiseBank::render(std::uint64_t first_sample, std::size_t n, v8f* acc)
{
  for (unsigned group : active_)
    runGroup(&groups_[group].env, &(*groups_[group].table)[0].v, kPeriod - 1,
             static_cast<std::size_t>(first_sample & (kPeriod - 1)), n, acc);
}

void NoiseBank::housekeeping(float threshold)
{
  std::size_t kept = 0;
  for (std::size_t k = 0; k < active_.size(); ++k)
  {
    Group& g = groups_[active_[k]];
    bool any = false;
    for (int lane = 0; lane < kLanes; ++lane)
    {
      if (g.env[lane] < threshold)
        g.env[lane] = 0.0f;
      else
        any = true;
    }
    if (any)
      active_[kept++] = active_[k];
    else
      is_active_[active_[k]] = 0;
  }
  active_.resize(kept);
}

void NoiseBank::reset()
{
  for (Group& g : groups_)
    g.env = splat(0.0f);
  std::fill(is_active_.begin(), is_active_.end(), 0);
  active_.clear();
}

}  // namespace drum_audio
