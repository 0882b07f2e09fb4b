#include "drum_audio/mode_bank.h"

#include <algorithm>
#include <cmath>

namespace drum_audio
{

namespace
{

// The hot loop, over K groups at once so that their recurrences overlap in the pipeline (each sample of
// one recurrence waits for a multiply and a subtraction: alone, it would leave the core mostly idle).
// Each group's output is added to acc in list order, exactly as one group at a time would, so batching
// never changes a bit. target_clones: AVX2 where the CPU has it (without FMA: contraction is off for the
// library), SSE2 elsewhere; both do the same IEEE operations lane by lane.
template <int K>
inline __attribute__((always_inline)) void runBatch(v8f* const* g, std::size_t n, v8f* acc)
{
  v8f p[K], q[K];  // y[n-1] and y[n-2], swapping roles every sample (two samples per pass: no moves)
  for (int k = 0; k < K; ++k)
  {
    p[k] = g[k][2];
    q[k] = g[k][3];
  }
  std::size_t i = 0;
  for (; i + 2 <= n; i += 2)
  {
    v8f sum = acc[i];
    for (int k = 0; k < K; ++k)
    {
      q[k] = g[k][0] * p[k] - g[k][1] * q[k];
      sum = sum + q[k];
    }
    acc[i] = sum;
    sum = acc[i + 1];
    for (int k = 0; k < K; ++k)
    {
      p[k] = g[k][0] * q[k] - g[k][1] * p[k];
      sum = sum + p[k];
    }
    acc[i + 1] = sum;
  }
  if (i < n)
  {
    v8f sum = acc[i];
    for (int k = 0; k < K; ++k)
    {
      const v8f y = g[k][0] * p[k] - g[k][1] * q[k];
      q[k] = p[k];
      p[k] = y;
      sum = sum + y;
    }
    acc[i] = sum;
  }
  for (int k = 0; k < K; ++k)
  {
    g[k][2] = p[k];
    g[k][3] = q[k];
  }
}

__attribute__((target_clones("avx2", "default"))) void run6(v8f* const* g, std::size_t n, v8f* acc)
{
  runBatch<6>(g, n, acc);
}

__attribute__((target_clones("avx2", "default"))) void run4(v8f* const* g, std::size_t n, v8f* acc)
{
  runBatch<4>(g, n, acc);
}

__attribute__((target_clones("avx2", "default"))) void run2(v8f* const* g, std::size_t n, v8f* acc)
{
  runBatch<2>(g, n, acc);
}

__attribute__((target_clones("avx2", "default"))) void run1(v8f* const* g, std::size_t n, v8f* acc)
{
  runBatch<1>(g, n, acc);
}

}  // namespace

std::size_t ModeBank::beginVoice()
{
  next_slot_ = groups_.size() * kLanes;
  return next_slot_;
}

bool ModeBank::addMode(double frequency_hz, double t60_s, double sample_rate)
{
  if (!(frequency_hz > 0.0) || frequency_hz >= 0.48 * sample_rate)
    return false;
  // Below 5 ms a mode would be a click; above 10 s its pole radius rounds to 1 in float.
  const double t60 = std::clamp(t60_s, 0.005, 10.0);
  const double w = 2.0 * M_PI * frequency_hz / sample_rate;
  const double r = std::pow(10.0, -3.0 / (t60 * sample_rate));
  if (next_slot_ == groups_.size() * kLanes)
  {
    groups_.push_back(Group{});
    Group& g = groups_.back();
    g.a1 = g.a2 = g.y1 = g.y2 = g.in = g.inv_sin2 = g.sin_w = g.pad = splat(0.0f);
    is_active_.push_back(0);
    active_.reserve(groups_.size());
    frequency_.resize(groups_.size() * kLanes, 0.0);
  }
  Group& g = groups_[next_slot_ / kLanes];
  const std::size_t lane = next_slot_ % kLanes;
  g.a1[lane] = static_cast<float>(2.0 * r * std::cos(w));
  g.a2[lane] = static_cast<float>(r * r);
  g.sin_w[lane] = static_cast<float>(std::sin(w));
  g.inv_sin2[lane] = static_cast<float>(1.0 / (std::sin(w) * std::sin(w)));
  frequency_[next_slot_] = frequency_hz;
  ++next_slot_;
  return true;
}

void ModeBank::activate(unsigned group)
{
  if (is_active_[group])
    return;
  is_active_[group] = 1;
  active_.insert(std::upper_bound(active_.begin(), active_.end(), group), group);
}

void ModeBank::strike(std::size_t first, const float* peaks, std::size_t count)
{
  for (std::size_t k = 0; k < count; ++k)
  {
    const std::size_t slot = first + k;
    Group& g = groups_[slot / kLanes];
    // The impulse response of the resonator is r^n sin((n+1)w) / sin(w): an input of peak*sin(w) rings
    // with that peak.
    g.in[slot % kLanes] += peaks[k] * g.sin_w[slot % kLanes];
  }
  for (std::size_t group = first / kLanes; group * kLanes < first + count; ++group)
    activate(static_cast<unsigned>(group));
  pending_ = true;
}

void ModeBank::render(std::size_t n, v8f* acc)
{
  if (n == 0)
    return;
  if (pending_)
  {
    // The strike sample (strikes happen only at the start of a render, at their onset): every ringing
    // group takes its input, which is zero for the groups that were not struck.
    for (unsigned j : active_)
    {
      Group& g = groups_[j];
      const v8f y = (g.a1 * g.y1 - g.a2 * g.y2) + g.in;
      acc[0] = acc[0] + y;
      g.y2 = g.y1;
      g.y1 = y;
      g.in = splat(0.0f);
    }
    pending_ = false;
    ++acc;
    --n;
  }
  const std::size_t count = active_.size();
  v8f* g[6];
  std::size_t k = 0;
  auto take = [&](int how_many) {
    for (int j = 0; j < how_many; ++j)
      g[j] = &groups_[active_[k + j]].a1;
    k += how_many;
  };
  while (count - k >= 6)
  {
    take(6);
    run6(g, n, acc);
  }
  if (count - k >= 4)
  {
    take(4);
    run4(g, n, acc);
  }
  if (count - k >= 2)
  {
    take(2);
    run2(g, n, acc);
  }
  if (count - k >= 1)
  {
    take(1);
    run1(g, n, acc);
  }
}

void ModeBank::housekeeping(float threshold)
{
  const float t2 = threshold * threshold;
  std::size_t kept = 0;
  for (std::size_t k = 0; k < active_.size(); ++k)
  {
    Group& g = groups_[active_[k]];
    // For a sine of amplitude A, y1^2 + y2^2 - 2cos(w) y1 y2 = A^2 sin^2(w) at every phase; a1 ~ 2cos(w).
    const v8f a2 = (g.y1 * g.y1 + g.y2 * g.y2 - g.a1 * g.y1 * g.y2) * g.inv_sin2;
    float loudest = 0.0f;
    for (int lane = 0; lane < kLanes; ++lane)
      loudest = std::max(loudest, std::fabs(a2[lane]));
    if (loudest < t2)
    {
      g.y1 = g.y2 = splat(0.0f);
      is_active_[active_[k]] = 0;
    }
    else
    {
      active_[kept++] = active_[k];
    }
  }
  active_.resize(kept);
}

void ModeBank::reset()
{
  for (Group& g : groups_)
    g.y1 = g.y2 = g.in = splat(0.0f);
  std::fill(is_active_.begin(), is_active_.end(), 0);
  active_.clear();
  pending_ = false;
}

}  // namespace drum_audio
