// WAV files through libsndfile: reading a drum sample, writing the synth's output without ever leaving a
// half-written file under its final name.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

typedef struct sf_private_tag SNDFILE;

namespace drum_audio
{

struct WavData
{
  std::uint32_t sample_rate = 0;
  std::vector<float> samples;  // mono: channels averaged
};

// Throws SynthError naming the file on any failure.
WavData readWav(const std::string& path);

// Band-limited (Kaiser-windowed sinc) resampling, done once when a sample is loaded.
std::vector<float> resample(const std::vector<float>& in, std::uint32_t from_rate, std::uint32_t to_rate);

// Writes PATH.partial and renames it to PATH on commit(); destroyed without commit, it removes the partial
// file, so that an error never leaves output under the final name.
class WavWriter
{
public:
  enum class Format
  {
    Float32,
    Pcm16
  };
  // `channels` > 1: write() takes interleaved frames (left, right, ...).
  WavWriter(const std::string& path, std::uint32_t sample_rate, Format format = Format::Float32, int channels = 1);
  ~WavWriter();
  WavWriter(const WavWriter&) = delete;
  WavWriter& operator=(const WavWriter&) = delete;

  // n frames: n * channels samples.
  void write(const float* samples, std::size_t n);
  void commit();
  std::uint64_t frames() const { return frames_; }
  const std::string& path() const { return path_; }

private:
  std::string path_;
  std::string partial_;
  SNDFILE* file_ = nullptr;
  std::uint64_t frames_ = 0;
  bool committed_ = false;
};

}  // namespace drum_audio
