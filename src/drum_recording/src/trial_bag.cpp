#include "drum_recording/trial_bag.h"

#include <ros/serialization.h>

#include <algorithm>
#include <cstring>
#include <optional>

namespace drum_recording
{
namespace
{
// A bag refuses receipt times before TIME_MIN (a recorder may get a message before its first /clock).
ros::Time bagTime(const ros::Time& t)
{
  return std::max(t, ros::TIME_MIN);
}

// Fields of a serialised message read in place, at their byte offsets (ROS 1 serialisation: little-endian, a
// string as its uint32 length and its bytes): the coverage needs a stamp or two of each message, and deserialising
// a whole image or audio chunk for them cost the recorder as much as the bag's writing. Empty past the end.
class SerialisedFields
{
public:
  SerialisedFields(const std::vector<std::uint8_t>& bytes) : bytes_(bytes) {}

  template <typename T>
  std::optional<T> at(std::size_t offset) const
  {
    if (offset + sizeof(T) > bytes_.size())
      return std::nullopt;
    T value;
    std::memcpy(&value, bytes_.data() + offset, sizeof(T));
    return value;
  }
  std::optional<ros::Time> time(std::size_t offset) const
  {
    const auto sec = at<std::uint32_t>(offset), nsec = at<std::uint32_t>(offset + 4);
    if (!sec || !nsec)
      return std::nullopt;
    return ros::Time(*sec, *nsec);
  }
  // Where the fields after a std_msgs/Header at `offset` (seq, stamp, frame_id) begin.
  std::optional<std::size_t> afterHeader(std::size_t offset = 0) const
  {
    const auto frame_id = at<std::uint32_t>(offset + 12);
    if (!frame_id)
      return std::nullopt;
    return offset + 16 + *frame_id;
  }

private:
  const std::vector<std::uint8_t>& bytes_;
};
}  // namespace

TrialBag::TrialBag(std::set<std::string> latched_topics, bool trial_done)
  : latched_topics_(std::move(latched_topics))
  , wait_for_trial_done_(trial_done)
{
}

void TrialBag::open(const std::string& path, const ros::Time& now)
{
  if (open_)
  {
    try
    {
      close();
    }
    catch (const BagWriteError&)
    {
      // The bag before was never stopped: nobody is left to hear why it could not be written whole.
    }
  }
  bag_ = std::make_unique<BagWriter>(path);
  open_ = true;
  path_ = path;
  error_.clear();
  written_ = 0;
  for (const auto& [topic, msg] : latched_)
    append(topic, now, MessageType{ msg.datatype, msg.md5sum, msg.definition }, msg.bytes);
}

void TrialBag::append(const std::string& topic, const ros::Time& receipt, const MessageType& type,
                      const std::vector<std::uint8_t>& bytes)
{
  if (!bag_)
    return;
  try
  {
    bag_->writeSerialised(topic, bagTime(receipt), type.datatype, type.md5sum, type.definition, bytes.data(),
                          static_cast<std::uint32_t>(bytes.size()));
    ++written_;
  }
  catch (const BagWriteError& e)
  {
    error_ = e.what();
    bag_.reset();
  }
}

void TrialBag::writeSerialised(const std::string& topic, const ros::Time& receipt, const MessageType& type)
{
  if (latched_topics_.count(topic))
    latched_[topic] =
        Serialised{ std::string(type.datatype), std::string(type.md5sum), std::string(type.definition), bytes_ };
  track(topic, type.datatype);
  append(topic, receipt, type, bytes_);
}

std::uint64_t TrialBag::close()
{
  const std::uint64_t written = written_;
  const std::unique_ptr<BagWriter> bag = std::move(bag_);
  open_ = false;
  written_ = 0;
  if (bag)
    bag->close();
  if (!error_.empty())
    throw BagWriteError(error_);
  return written;
}

ros::Time TrialBag::audioCoverage() const
{
  if (sample_rate_ == 0)
    return ros::Time();
  ros::Time t;
  t.fromNSec(audio_end_sample_ * 1000000000ull / sample_rate_);
  return t;
}

ros::Time TrialBag::stampCoverage() const
{
  if (stamped_.empty())
    return ros::TIME_MAX;
  ros::Time lowest = ros::TIME_MAX;
  for (const auto& [datatype, stamp] : stamped_)
    lowest = std::min(lowest, stamp);
  return lowest;
}

void TrialBag::track(const std::string& topic, std::string_view datatype)
{
  const bool stamped = datatype == "sensor_msgs/JointState" || datatype == "sensor_msgs/Image";
  const bool tf = datatype == "tf2_msgs/TFMessage" && !latched_topics_.count(topic);
  const bool hits = datatype == "drum_msgs/DrumHits", audio = datatype == "drum_msgs/AudioChunk";
  const bool done = datatype == "drum_msgs/TrialDone";
  if (!stamped && !tf && !hits && !audio && !done)
    return;
  const SerialisedFields fields(bytes_);
  if (stamped)  // header.stamp
  {
    if (const auto stamp = fields.time(4))
      stamped_[topic] = std::max(stamped_[topic], *stamp);
  }
  else if (tf)  // transforms[0].header.stamp, after the array's length
  {
    const auto count = fields.at<std::uint32_t>(0);
    const auto stamp = fields.time(8);
    if (count && *count > 0 && stamp)
      stamped_[topic] = std::max(stamped_[topic], *stamp);
  }
  else if (done)  // header, trial, start, end
  {
    const auto end = fields.afterHeader();
    if (const auto trial_end = end ? fields.time(*end + 12) : std::nullopt)
      trial_done_end_ = std::max(trial_done_end_, *trial_end);
  }
  else if (hits)  // header, window_start, window_end
  {
    const auto end = fields.afterHeader();
    if (const auto window_end = end ? fields.time(*end + 8) : std::nullopt)
      hits_end_ = std::max(hits_end_, *window_end);
  }
  else  // header, sample_rate, first_sample, samples (their count first)
  {
    const auto end = fields.afterHeader();
    if (!end)
      return;
    const auto rate = fields.at<std::uint32_t>(*end);
    const auto first = fields.at<std::uint64_t>(*end + 4);
    const auto count = fields.at<std::uint32_t>(*end + 12);
    if (!rate || !first || !count)
      return;
    sample_rate_ = *rate;
    audio_end_sample_ = std::max<std::uint64_t>(audio_end_sample_, *first + *count);
  }
}

}  // namespace drum_recording
