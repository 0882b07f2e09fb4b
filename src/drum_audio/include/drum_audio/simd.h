// Eight-lane float and integer vectors (GCC vector extensions). The synth keeps one oscillator or noise
// channel per lane and never sums across lanes except in sumLanes, whose order is fixed, so results are
// the same bit for bit whether the compiler lowers a vector to one AVX register or to two SSE registers.
#pragma once

#include <cstdint>

namespace drum_audio
{

constexpr int kLanes = 8;
// Storage of these vectors must be 32-byte aligned by hand (alignas on the struct or array that holds
// them): GCC gives them only 16 when AVX is not enabled for the whole file, yet the AVX2 clones of the hot
// loops use aligned 32-byte loads.
typedef float v8f __attribute__((vector_size(32)));
typedef std::uint32_t v8u __attribute__((vector_size(32)));
typedef std::int32_t v8i __attribute__((vector_size(32)));

// These helpers are inline and never cross a library boundary, so GCC's note that AVX-sized vectors are
// passed differently with and without AVX does not apply.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"

inline v8f splat(float x)
{
  return v8f{ x, x, x, x, x, x, x, x };
}

// A fixed pairwise order: the one place where lanes meet.
inline float sumLanes(v8f v)
{
  return ((v[0] + v[1]) + (v[2] + v[3])) + ((v[4] + v[5]) + (v[6] + v[7]));
}

#pragma GCC diagnostic pop

}  // namespace drum_audio
