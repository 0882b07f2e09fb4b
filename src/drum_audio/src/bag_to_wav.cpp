// bag_to_wav BAG OUT.wav: the /drum/audio stream of a recorded bag as a WAV file.
#include "drum_audio/bag_audio.h"
#include "drum_audio/voice.h"
#include "drum_audio/wav_io.h"

#include <rosbag/bag.h>
#include <rosbag/exceptions.h>

#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

namespace
{

const char* kUsage = R"(usage: bag_to_wav BAG OUT.wav [options]

Writes the AudioChunk stream of a bag as a mono WAV file at the stream's sample rate. The WAV starts at
the first recorded sample (or at sample 0 with --from-zero). A gap in the stream is filled with silence
and reported; chunks that overlap, or a change of sample rate, are errors. OUT.wav is written as
OUT.wav.partial and renamed when complete.

options:
  --topic NAME   the AudioChunk topic (default /drum/audio)
  --from-zero    pad with silence from sample 0, so that WAV sample i is stream sample i
  --pcm16        16-bit PCM instead of 32-bit float samples
  -h, --help     this text
)";

[[noreturn]] void usageError(const std::string& message)
{
  std::cerr << "bag_to_wav: " << message << "\n(bag_to_wav --help for usage)\n";
  std::exit(2);
}

void writeSilence(drum_audio::WavWriter& wav, std::uint64_t n)
{
  static const std::vector<float> zeros(1 << 14, 0.0f);
  while (n > 0)
  {
    const std::size_t k = static_cast<std::size_t>(std::min<std::uint64_t>(n, zeros.size()));
    wav.write(zeros.data(), k);
    n -= k;
  }
}

}  // namespace

int main(int argc, char** argv)
{
  std::vector<std::string> positional;
  std::string topic = "/drum/audio";
  bool from_zero = false, pcm16 = false;
  for (int i = 1; i < argc; ++i)
  {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help")
    {
      std::cout << kUsage;
      return 0;
    }
    else if (a == "--topic")
    {
      if (i + 1 >= argc)
        usageError("--topic needs a value");
      topic = argv[++i];
    }
    else if (a == "--from-zero")
      from_zero = true;
    else if (a == "--pcm16")
      pcm16 = true;
    else if (a.size() > 1 && a[0] == '-')
      usageError("unknown option " + a);
    else
      positional.push_back(a);
  }
  if (positional.size() != 2)
    usageError("expected BAG and OUT.wav");
  const std::string& bag_path = positional[0];
  const std::string& out_path = positional[1];

  try
  {
    rosbag::Bag bag;
    drum_audio::openBag(bag, bag_path);
    const drum_audio::BagAudio audio =
        drum_audio::readBagAudio(bag, bag_path, topic, [&](std::uint64_t n, std::uint64_t before) {
          std::fprintf(stderr, "bag_to_wav: %s: gap of %llu samples before sample %llu, filled with silence\n",
                       bag_path.c_str(), static_cast<unsigned long long>(n), static_cast<unsigned long long>(before));
        });
    const std::uint64_t first = from_zero ? 0 : audio.first_sample;
    drum_audio::WavWriter wav(out_path, audio.sample_rate,
                              pcm16 ? drum_audio::WavWriter::Format::Pcm16 : drum_audio::WavWriter::Format::Float32);
    writeSilence(wav, audio.first_sample - first);
    wav.write(audio.samples.data(), audio.samples.size());
    wav.commit();
    std::fprintf(stderr,
                 "bag_to_wav: %s: %llu chunks, samples %llu..%llu at %u Hz (%.3f s), %llu gaps (%llu samples)\n",
                 out_path.c_str(), static_cast<unsigned long long>(audio.chunks),
                 static_cast<unsigned long long>(first), static_cast<unsigned long long>(audio.end()),
                 audio.sample_rate, static_cast<double>(audio.end() - first) / audio.sample_rate,
                 static_cast<unsigned long long>(audio.gaps), static_cast<unsigned long long>(audio.gap_samples));
    return 0;
  }
  catch (const rosbag::BagException& e)
  {
    std::cerr << "bag_to_wav: " << bag_path << ": cannot read the bag (truncated, corrupt or not a bag?): " << e.what()
              << "\n";
  }
  catch (const std::exception& e)
  {
    std::cerr << "bag_to_wav: " << e.what() << "\n";
  }
  return 1;
}
