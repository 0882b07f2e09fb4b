// bag_to_wav BAG OUT.wav: the /drum/audio stream of a recorded bag as a WAV file.
#include "drum_audio/voice.h"
#include "drum_audio/wav_io.h"

#include <drum_msgs/AudioChunk.h>
#include <rosbag/bag.h>
#include <rosbag/exceptions.h>
#include <rosbag/view.h>

#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <set>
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
    try
    {
      bag.open(bag_path, rosbag::bagmode::Read);
    }
    catch (const rosbag::BagUnindexedException&)
    {
      throw drum_audio::SynthError(bag_path + ": the bag has no index (truncated, or its recording never finished); "
                                              "`rosbag reindex` may recover it");
    }
    rosbag::View view(bag, rosbag::TopicQuery(topic));
    if (view.size() == 0)
    {
      rosbag::View all(bag);
      std::set<std::string> topics;
      for (const auto* c : all.getConnections())
        topics.insert(c->topic);
      std::string list;
      for (const auto& t : topics)
        list += (list.empty() ? "" : " ") + t;
      throw drum_audio::SynthError(bag_path + ": no messages on " + topic +
                                   (list.empty() ? " (the bag is empty)" : " (topics in the bag: " + list + ")"));
    }

    std::unique_ptr<drum_audio::WavWriter> wav;
    std::uint32_t rate = 0;
    std::uint64_t first = 0, next = 0, gaps = 0, gap_samples = 0, chunks = 0;
    for (const rosbag::MessageInstance& m : view)
    {
      const auto chunk = m.instantiate<drum_msgs::AudioChunk>();
      if (!chunk)
        throw drum_audio::SynthError(bag_path + ": " + topic + " holds " + m.getDataType() +
                                     " messages, not drum_msgs/AudioChunk (or a different version of it)");
      if (!wav)
      {
        if (chunk->sample_rate == 0)
          throw drum_audio::SynthError(bag_path + ": the first chunk on " + topic + " has a sample rate of 0");
        rate = chunk->sample_rate;
        first = from_zero ? 0 : chunk->first_sample;
        next = first;
        wav = std::make_unique<drum_audio::WavWriter>(
            out_path, rate, pcm16 ? drum_audio::WavWriter::Format::Pcm16 : drum_audio::WavWriter::Format::Float32);
      }
      if (chunk->sample_rate != rate)
        throw drum_audio::SynthError(bag_path + ": the sample rate changes from " + std::to_string(rate) + " to " +
                                     std::to_string(chunk->sample_rate) + " Hz at sample " +
                                     std::to_string(chunk->first_sample));
      if (chunk->first_sample < next)
        throw drum_audio::SynthError(bag_path + ": a chunk at sample " + std::to_string(chunk->first_sample) +
                                     " overlaps the audio already read up to sample " + std::to_string(next));
      if (chunk->first_sample > next)
      {
        if (!from_zero || next != 0 || chunks > 0)
        {
          ++gaps;
          gap_samples += chunk->first_sample - next;
          std::fprintf(stderr, "bag_to_wav: %s: gap of %llu samples before sample %llu, filled with silence\n",
                       bag_path.c_str(), static_cast<unsigned long long>(chunk->first_sample - next),
                       static_cast<unsigned long long>(chunk->first_sample));
        }
        writeSilence(*wav, chunk->first_sample - next);
      }
      wav->write(chunk->samples.data(), chunk->samples.size());
      next = chunk->first_sample + chunk->samples.size();
      ++chunks;
    }
    wav->commit();
    std::fprintf(stderr,
                 "bag_to_wav: %s: %llu chunks, samples %llu..%llu at %u Hz (%.3f s), %llu gaps (%llu samples)\n",
                 out_path.c_str(), static_cast<unsigned long long>(chunks), static_cast<unsigned long long>(first),
                 static_cast<unsigned long long>(next), rate, static_cast<double>(next - first) / rate,
                 static_cast<unsigned long long>(gaps), static_cast<unsigned long long>(gap_samples));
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
