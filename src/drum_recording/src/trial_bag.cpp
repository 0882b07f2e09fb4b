#include "drum_recording/trial_bag.h"

#include <drum_msgs/AudioChunk.h>
#include <drum_msgs/DrumHits.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <tf2_msgs/TFMessage.h>

#include <algorithm>

namespace drum_recording
{
namespace
{
// rosbag refuses receipt times before TIME_MIN (a recorder may get a message before its first /clock).
ros::Time bagTime(const ros::Time& t)
{
  return std::max(t, ros::TIME_MIN);
}
}  // namespace

TrialBag::TrialBag(std::set<std::string> latched_topics) : latched_topics_(std::move(latched_topics)) {}

void TrialBag::open(const std::string& path, const ros::Time& now)
{
  close();
  auto bag = std::make_unique<rosbag::Bag>();
  bag->open(path, rosbag::bagmode::Write);
  bag_ = std::move(bag);
  path_ = path;
  written_ = 0;
  for (const auto& [topic, msg] : latched_)
  {
    bag_->write(topic, bagTime(now), msg);
    ++written_;
  }
}

void TrialBag::write(const std::string& topic, const ros::Time& receipt, const topic_tools::ShapeShifter::ConstPtr& msg)
{
  if (latched_topics_.count(topic))
    latched_[topic] = msg;
  track(topic, *msg);
  if (!bag_)
    return;
  bag_->write(topic, bagTime(receipt), msg);
  ++written_;
}

std::uint64_t TrialBag::close()
{
  const std::uint64_t written = written_;
  if (bag_)
    bag_->close();
  bag_.reset();
  written_ = 0;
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

void TrialBag::track(const std::string& topic, const topic_tools::ShapeShifter& msg)
{
  const std::string& datatype = msg.getDataType();
  if (datatype == "sensor_msgs/JointState")
    stamped_[topic] = std::max(stamped_[topic], msg.instantiate<sensor_msgs::JointState>()->header.stamp);
  else if (datatype == "sensor_msgs/Image")
    stamped_[topic] = std::max(stamped_[topic], msg.instantiate<sensor_msgs::Image>()->header.stamp);
  else if (datatype == "tf2_msgs/TFMessage" && !latched_topics_.count(topic))
  {
    const auto tf = msg.instantiate<tf2_msgs::TFMessage>();
    if (!tf->transforms.empty())
      stamped_[topic] = std::max(stamped_[topic], tf->transforms.front().header.stamp);
  }
  if (datatype == "drum_msgs/DrumHits")
    hits_end_ = std::max(hits_end_, msg.instantiate<drum_msgs::DrumHits>()->window_end);
  else if (datatype == "drum_msgs/AudioChunk")
  {
    const auto chunk = msg.instantiate<drum_msgs::AudioChunk>();
    sample_rate_ = chunk->sample_rate;
    audio_end_sample_ = std::max<std::uint64_t>(audio_end_sample_, chunk->first_sample + chunk->samples.size());
  }
}

}  // namespace drum_recording
