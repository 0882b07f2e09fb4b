// Sim time <-> sample index, in integers: the sample of a time is round(t * rate), computed from integer
// nanoseconds so that it never depends on how a float happened to accumulate.
#pragma once

#include <cstdint>

namespace drum_audio
{

constexpr std::uint64_t kNanosPerSecond = 1000000000ull;

// round(ns * rate / 1e9), halves rounded up.
inline std::uint64_t sampleAtNanos(std::uint64_t ns, std::uint32_t rate)
{
  return static_cast<std::uint64_t>((static_cast<unsigned __int128>(ns) * rate + kNanosPerSecond / 2) /
                                    kNanosPerSecond);
}

// The time of a sample, rounded to the nearest nanosecond (halves up).
inline std::uint64_t nanosAtSample(std::uint64_t sample, std::uint32_t rate)
{
  return static_cast<std::uint64_t>((static_cast<unsigned __int128>(sample) * kNanosPerSecond + rate / 2) / rate);
}

}  // namespace drum_audio
