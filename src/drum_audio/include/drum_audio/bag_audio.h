// Reading a recorded bag with rosbag's C++ API, for the tools (bag_to_wav, bag_to_video): opening it with an error
// that names the bag, and its AudioChunk stream as one contiguous run of samples.
#pragma once

#include <rosbag/bag.h>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace drum_audio
{

// Opens `path` for reading; throws SynthError naming the bag when it is missing, unindexed (truncated, or its
// recording never finished) or not a bag.
void openBag(rosbag::Bag& bag, const std::string& path);

// "t1 t2 ..." of every topic in the bag, or "" for an empty bag.
std::string bagTopics(rosbag::Bag& bag);

// The error text for a topic without messages: "BAG: no messages on TOPIC (topics in the bag: ...)".
std::string noMessagesOn(rosbag::Bag& bag, const std::string& path, const std::string& topic);

struct BagAudio
{
  std::uint32_t sample_rate = 0;
  std::uint64_t first_sample = 0;  // stream index (since sim time 0) of samples[0]
  std::vector<float> samples;      // gaps filled with silence
  std::uint64_t chunks = 0, gaps = 0, gap_samples = 0;
  std::uint64_t end() const { return first_sample + samples.size(); }
};

// The AudioChunk stream of `topic`. A gap is filled with silence and reported through `on_gap` (its length and
// the sample it ends at); chunks that overlap, a change of sample rate, another message type or no message at all
// are SynthErrors naming the bag.
BagAudio readBagAudio(rosbag::Bag& bag, const std::string& path, const std::string& topic,
                      const std::function<void(std::uint64_t samples, std::uint64_t before)>& on_gap = {});

}  // namespace drum_audio
