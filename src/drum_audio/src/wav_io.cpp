#include "drum_audio/wav_io.h"

#include "drum_audio/voice.h"

#include <sndfile.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace drum_audio
{

WavData readWav(const std::string& path)
{
  SF_INFO info{};
  SNDFILE* file = sf_open(path.c_str(), SFM_READ, &info);
  if (!file)
    throw SynthError(path + ": cannot read the WAV file: " + sf_strerror(nullptr));
  if (info.channels < 1 || info.samplerate <= 0)
  {
    sf_close(file);
    throw SynthError(path + ": not a usable audio file (no channels or no sample rate)");
  }
  WavData wav;
  wav.sample_rate = static_cast<std::uint32_t>(info.samplerate);
  std::vector<float> frame_buffer(static_cast<std::size_t>(info.channels) * 4096);
  while (true)
  {
    const sf_count_t got = sf_readf_float(file, frame_buffer.data(), 4096);
    if (got <= 0)
      break;
    for (sf_count_t f = 0; f < got; ++f)
    {
      double sum = 0.0;
      for (int c = 0; c < info.channels; ++c)
        sum += frame_buffer[static_cast<std::size_t>(f * info.channels + c)];
      const float v = static_cast<float>(sum / info.channels);
      // Denormals would only slow the mix down; they are far below any audible level.
      wav.samples.push_back(std::fabs(v) < 1e-30f ? 0.0f : v);
    }
  }
  const int error = sf_error(file);
  sf_close(file);
  if (error != SF_ERR_NO_ERROR)
    throw SynthError(path + ": error while reading: " + sf_error_number(error));
  if (wav.samples.empty())
    throw SynthError(path + ": the WAV file has no samples");
  for (float v : wav.samples)
    if (!std::isfinite(v))
      throw SynthError(path + ": the WAV file has samples that are not finite numbers");
  return wav;
}

std::vector<float> resample(const std::vector<float>& in, std::uint32_t from_rate, std::uint32_t to_rate)
{
  if (from_rate == to_rate || in.empty())
    return in;
  const double ratio = static_cast<double>(from_rate) / to_rate;  // input samples per output sample
  // Going down, the kernel's cutoff drops to the new Nyquist frequency (and the kernel widens).
  const double cutoff = std::min(1.0, 1.0 / ratio);
  constexpr double kZeroCrossings = 24.0, kBeta = 8.6;
  const double half_width = kZeroCrossings / cutoff;
  const double i0_beta = std::cyl_bessel_i(0.0, kBeta);
  const std::size_t out_size = static_cast<std::size_t>(std::ceil(in.size() / ratio));
  std::vector<float> out(out_size);
  for (std::size_t j = 0; j < out_size; ++j)
  {
    const double t = j * ratio;
    const long first = static_cast<long>(std::ceil(t - half_width));
    const long last = static_cast<long>(std::floor(t + half_width));
    double sum = 0.0;
    for (long k = std::max(first, 0L); k <= last && k < static_cast<long>(in.size()); ++k)
    {
      const double x = t - k;
      const double u = x / half_width;
      const double window = std::cyl_bessel_i(0.0, kBeta * std::sqrt(std::max(0.0, 1.0 - u * u))) / i0_beta;
      const double arg = M_PI * cutoff * x;
      const double sinc = x == 0.0 ? 1.0 : std::sin(arg) / arg;
      sum += in[static_cast<std::size_t>(k)] * cutoff * sinc * window;
    }
    out[j] = static_cast<float>(sum);
  }
  return out;
}

WavWriter::WavWriter(const std::string& path, std::uint32_t sample_rate, Format format, int channels)
  : path_(path)
  , partial_(path + ".partial")
{
  if (channels < 1)
    throw SynthError(path + ": a WAV file needs at least one channel");
  SF_INFO info{};
  info.samplerate = static_cast<int>(sample_rate);
  info.channels = channels;
  info.format = SF_FORMAT_WAV | (format == Format::Float32 ? SF_FORMAT_FLOAT : SF_FORMAT_PCM_16);
  file_ = sf_open(partial_.c_str(), SFM_WRITE, &info);
  if (!file_)
    throw SynthError(partial_ + ": cannot write the WAV file: " + sf_strerror(nullptr));
  // Samples are in -1..1 already (the limiter sees to it); clipping is only a guard for 16-bit output.
  sf_command(file_, SFC_SET_CLIPPING, nullptr, SF_TRUE);
}

WavWriter::~WavWriter()
{
  if (file_)
    sf_close(file_);
  if (!committed_)
    std::remove(partial_.c_str());
}

void WavWriter::write(const float* samples, std::size_t n)
{
  if (n == 0)
    return;
  if (sf_writef_float(file_, samples, static_cast<sf_count_t>(n)) != static_cast<sf_count_t>(n))
    throw SynthError(partial_ + ": write failed: " + sf_strerror(file_));
  frames_ += n;
}

void WavWriter::commit()
{
  const int rc = sf_close(file_);
  file_ = nullptr;
  if (rc != 0)
    throw SynthError(partial_ + ": closing the WAV file failed: " + sf_error_number(rc));
  if (std::rename(partial_.c_str(), path_.c_str()) != 0)
    throw SynthError(path_ + ": cannot rename " + partial_ + " to it");
  committed_ = true;
}

}  // namespace drum_audio
