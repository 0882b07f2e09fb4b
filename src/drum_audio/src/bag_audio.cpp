#include "drum_audio/bag_audio.h"

#include "drum_audio/voice.h"

#include <drum_msgs/AudioChunk.h>
#include <rosbag/exceptions.h>
#include <rosbag/view.h>

#include <set>

namespace drum_audio
{

void openBag(rosbag::Bag& bag, const std::string& path)
{
  try
  {
    bag.open(path, rosbag::bagmode::Read);
  }
  catch (const rosbag::BagUnindexedException&)
  {
    throw SynthError(path +
                     ": the bag has no index (truncated, or its recording never finished); "
                     "`rosbag reindex` may recover it");
  }
  catch (const rosbag::BagException& e)
  {
    throw SynthError(path + ": cannot read the bag (truncated, corrupt or not a bag?): " + e.what());
  }
}

std::string bagTopics(rosbag::Bag& bag)
{
  rosbag::View all(bag);
  std::set<std::string> topics;
  for (const auto* c : all.getConnections())
    topics.insert(c->topic);
  std::string list;
  for (const auto& t : topics)
    list += (list.empty() ? "" : " ") + t;
  return list;
}

std::string noMessagesOn(rosbag::Bag& bag, const std::string& path, const std::string& topic)
{
  const std::string list = bagTopics(bag);
  return path + ": no messages on " + topic +
         (list.empty() ? " (the bag is empty)" : " (topics in the bag: " + list + ")");
}

BagAudio readBagAudio(rosbag::Bag& bag, const std::string& path, const std::string& topic,
                      const std::function<void(std::uint64_t, std::uint64_t)>& on_gap)
{
  rosbag::View view(bag, rosbag::TopicQuery(topic));
  if (view.size() == 0)
    throw SynthError(noMessagesOn(bag, path, topic));
  BagAudio a;
  for (const rosbag::MessageInstance& m : view)
  {
    const auto chunk = m.instantiate<drum_msgs::AudioChunk>();
    if (!chunk)
      throw SynthError(path + ": " + topic + " holds " + m.getDataType() +
                       " messages, not drum_msgs/AudioChunk (or a different version of it)");
    if (a.chunks == 0)
    {
      if (chunk->sample_rate == 0)
        throw SynthError(path + ": the first chunk on " + topic + " has a sample rate of 0");
      a.sample_rate = chunk->sample_rate;
      a.first_sample = chunk->first_sample;
    }
    if (chunk->sample_rate != a.sample_rate)
      throw SynthError(path + ": the sample rate changes from " + std::to_string(a.sample_rate) + " to " +
                       std::to_string(chunk->sample_rate) + " Hz at sample " + std::to_string(chunk->first_sample));
    const std::uint64_t next = a.end();
    if (chunk->first_sample < next)
      throw SynthError(path + ": a chunk at sample " + std::to_string(chunk->first_sample) +
                       " overlaps the audio already read up to sample " + std::to_string(next));
    if (chunk->first_sample > next)
    {
      ++a.gaps;
      a.gap_samples += chunk->first_sample - next;
      if (on_gap)
        on_gap(chunk->first_sample - next, chunk->first_sample);
      a.samples.resize(a.samples.size() + (chunk->first_sample - next), 0.0f);
    }
    a.samples.insert(a.samples.end(), chunk->samples.begin(), chunk->samples.end());
    ++a.chunks;
  }
  return a;
}

}  // namespace drum_audio
