// Spectra for the tests: a plain radix-2 FFT (power of two sizes) and what is measured from it.
#pragma once

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstddef>
#include <vector>

namespace spectrum
{

inline void fft(std::vector<std::complex<double>>& a)
{
  const std::size_t n = a.size();
  for (std::size_t i = 1, j = 0; i < n; ++i)
  {
    std::size_t bit = n >> 1;
    for (; j & bit; bit >>= 1)
      j ^= bit;
    j ^= bit;
    if (i < j)
      std::swap(a[i], a[j]);
  }
  for (std::size_t len = 2; len <= n; len <<= 1)
  {
    const std::complex<double> w = std::polar(1.0, -2.0 * M_PI / len);
    for (std::size_t i = 0; i < n; i += len)
    {
      std::complex<double> wk = 1.0;
      for (std::size_t k = 0; k < len / 2; ++k, wk *= w)
      {
        const auto u = a[i + k], v = a[i + k + len / 2] * wk;
        a[i + k] = u + v;
        a[i + k + len / 2] = u - v;
      }
    }
  }
}

// Power spectrum of x[from, from + n) (n a power of two), Hann-windowed; bin k is k * rate / n Hz.
inline std::vector<double> power(const std::vector<float>& x, std::size_t from, std::size_t n)
{
  std::vector<std::complex<double>> a(n);
  for (std::size_t i = 0; i < n; ++i)
  {
    const double w = 0.5 - 0.5 * std::cos(2.0 * M_PI * i / n);
    a[i] = from + i < x.size() ? w * x[from + i] : 0.0;
  }
  fft(a);
  std::vector<double> p(n / 2);
  for (std::size_t k = 0; k < n / 2; ++k)
    p[k] = std::norm(a[k]);
  return p;
}

// The power-weighted mean frequency.
inline double centroid(const std::vector<double>& p, double rate)
{
  const std::size_t n = p.size() * 2;
  double num = 0.0, den = 0.0;
  for (std::size_t k = 1; k < p.size(); ++k)
  {
    num += p[k] * k * rate / n;
    den += p[k];
  }
  return num / den;
}

// The frequency of the strongest bin between lo and hi Hz.
inline double dominant(const std::vector<double>& p, double rate, double lo, double hi)
{
  const std::size_t n = p.size() * 2;
  std::size_t best = 0;
  for (std::size_t k = 1; k < p.size(); ++k)
  {
    const double f = k * rate / n;
    if (f >= lo && f <= hi && (best == 0 || p[k] > p[best]))
      best = k;
  }
  return best * rate / n;
}

}  // namespace spectrum
