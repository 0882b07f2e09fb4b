#include "drum_audio/noise_bank.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstring>
#include <vector>

using drum_audio::NoiseBank;
using drum_audio::v8f;

namespace
{

constexpr double kRate = 44100.0;

std::vector<float> floorOf(const NoiseBank& bank, std::uint64_t first, std::size_t n)
{
  std::vector<float> out(n, 0.0f);
  bank.renderFloor(first, n, out.data());
  return out;
}

// Renders lanes (summed) from `first`, n samples, in pieces of `piece`.
std::vector<float> lanesOf(NoiseBank& bank, std::uint64_t first, std::size_t n, std::size_t piece)
{
  std::vector<float> out;
  alignas(32) v8f acc[256];
  while (out.size() < n)
  {
    const std::size_t len = std::min({ piece, n - out.size(), std::size_t{ 256 } });
    for (std::size_t i = 0; i < len; ++i)
      acc[i] = drum_audio::splat(0.0f);
    bank.render(first + out.size(), len, acc);
    for (std::size_t i = 0; i < len; ++i)
      out.push_back(drum_audio::sumLanes(acc[i]));
  }
  return out;
}

double rms(const std::vector<float>& x, std::size_t from, std::size_t n)
{
  double e = 0.0;
  for (std::size_t i = from; i < from + n; ++i)
    e += static_cast<double>(x[i]) * x[i];
  return std::sqrt(e / n);
}

}  // namespace

TEST(NoiseFloor, HasItsRmsAndIsOffAtZero)
{
  NoiseBank bank(7);
  bank.setFloor(0.01);
  const auto x = floorOf(bank, 0, 200000);
  EXPECT_NEAR(rms(x, 0, x.size()), 0.01, 0.0002);
  double mean = 0.0;
  for (float v : x)
    mean += v;
  EXPECT_NEAR(mean / x.size(), 0.0, 1e-4);

  NoiseBank off(7);
  off.setFloor(0.0);
  EXPECT_FALSE(off.floorOn());
  for (float v : floorOf(off, 0, 1000))
    ASSERT_EQ(v, 0.0f);
}

TEST(NoiseFloor, IsSeededAndDependsOnlyOnTheSampleIndex)
{
  NoiseBank a(1), b(1), c(2);
  a.setFloor(0.1);
  b.setFloor(0.1);
  c.setFloor(0.1);
  const auto whole = floorOf(a, 0, 5000);
  // Started later, and in odd pieces: the same samples at the same indices.
  std::vector<float> late;
  for (std::uint64_t first = 1234; first < 5000; first += 13)
  {
    const auto piece = floorOf(b, first, std::min<std::uint64_t>(13, 5000 - first));
    late.insert(late.end(), piece.begin(), piece.end());
  }
  ASSERT_EQ(std::memcmp(late.data(), whole.data() + 1234, late.size() * sizeof(float)), 0);
  EXPECT_EQ(whole[10], 0.1f * 1.7320508f * a.floorNoise(10));
  // Another seed, other noise.
  const auto other = floorOf(c, 0, 5000);
  int same = 0;
  for (std::size_t i = 0; i < whole.size(); ++i)
    same += whole[i] == other[i];
  EXPECT_LT(same, 10);
}

TEST(NoiseBank, ALaneHasItsRmsItsBandAndItsDecay)
{
  NoiseBank bank(3);
  bank.addLane(4000.0, 3000.0, 0.2, kRate);
  bank.prepare();
  bank.excite(0, 0.5f);
  const auto x = lanesOf(bank, 0, 44100, 441);
  // The envelope starts at the excitation's RMS and falls 60 dB in 0.2 s.
  EXPECT_NEAR(rms(x, 0, 441), 0.5 * std::pow(10.0, -3.0 * 220.0 / 0.2 / kRate), 0.05);
  EXPECT_NEAR(20 * std::log10(rms(x, 8820 - 220, 441) / rms(x, 0, 441)), -60.0, 2.0);
  // Most of its energy lies in the band around 4 kHz.
  double in_band = 0.0, total = 0.0;
  const std::size_t n = 2048;
  for (std::size_t k = 1; k < n / 2; ++k)
  {
    std::complex<double> s = 0.0;
    for (std::size_t i = 0; i < n; ++i)
      s += static_cast<double>(x[i]) * std::polar(1.0, -2.0 * M_PI * k * i / n);
    const double f = k * kRate / n, p = std::norm(s);
    total += p;
    if (f > 2000.0 && f < 7000.0)
      in_band += p;
  }
  EXPECT_GT(in_band / total, 0.6);
}

TEST(NoiseBank, OverlappingExcitationsAddAndSilenceIsExact)
{
  NoiseBank bank(3);
  bank.addLane(9000.0, 8000.0, 0.05, kRate);
  bank.prepare();
  EXPECT_FALSE(bank.active());
  bank.excite(0, 0.2f);
  bank.excite(0, 0.3f);
  const auto x = lanesOf(bank, 100, 441, 441);
  EXPECT_NEAR(rms(x, 0, 100), 0.5, 0.1);
  for (int i = 0; i < 100 && bank.active(); ++i)
  {
    lanesOf(bank, 0, 256, 256);
    bank.housekeeping(1e-6f);
  }
  EXPECT_FALSE(bank.active());
  for (float v : lanesOf(bank, 0, 256, 256))
    ASSERT_EQ(v, 0.0f);
}

TEST(NoiseBank, ChunksOfAnySizeGiveTheSameBits)
{
  auto make = [] {
    NoiseBank bank(11);
    for (int lane = 0; lane < 10; ++lane)  // two groups
      bank.addLane(500.0 * (lane + 1), 2000.0, 0.3, kRate);
    bank.prepare();
    bank.excite(0, 1.0f);
    bank.excite(9, 0.5f);
    return bank;
  };
  NoiseBank a = make(), b = make();
  const auto whole = lanesOf(a, 1000, 20000, 256);
  const auto pieces = lanesOf(b, 1000, 20000, 7);
  ASSERT_EQ(std::memcmp(whole.data(), pieces.data(), whole.size() * sizeof(float)), 0);
}
