// One trial's bag for a long-lived recorder: topics of any type (typed messages, or ShapeShifter) are written as they
// come, the last message of each latched topic is re-written at the start of every bag (a latched publisher sends it
// only once per connection), and the coverage of the sim-time streams is tracked so the recorder knows when everything
// up to a trial's end has arrived. Needs no ROS master.
#pragma once

#include "drum_recording/bag_writer.h"

#include <ros/message_traits.h>
#include <ros/serialization.h>
#include <ros/time.h>

#include <cstdint>
#include <cstring>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

namespace drum_recording
{

class TrialBag
{
public:
  // With trial_done, a trial is covered only once its drum_msgs/TrialDone has come too: the simulator sends it after
  // every other message of the trial, so a recorder in its process then has them all (in the order they were sent).
  explicit TrialBag(std::set<std::string> latched_topics, bool trial_done = false);

  // Opens a new bag and writes the cached latched messages to it; throws BagWriteError.
  void open(const std::string& path, const ros::Time& now);
  // Writes when a bag is open; always updates the latched cache and the coverage. M: any message type with ROS 1
  // traits, topic_tools::ShapeShifter included. A bag that cannot be written (a full disk) takes no more messages,
  // and close() reports why. header_seq, for a message with a std_msgs/Header first: the seq to write in it, as
  // roscpp's serialisation numbers each message of a publication (a message handed over without serialisation has
  // none).
  template <typename M>
  void write(const std::string& topic, const ros::Time& receipt, const M& msg,
             std::optional<std::uint32_t> header_seq = std::nullopt)
  {
    bytes_.resize(ros::serialization::serializationLength(msg));
    ros::serialization::OStream out(bytes_.data(), static_cast<std::uint32_t>(bytes_.size()));
    ros::serialization::serialize(out, msg);
    if constexpr (ros::message_traits::HasHeader<M>::value)
      if (header_seq)
        std::memcpy(bytes_.data(), &*header_seq, sizeof(std::uint32_t));
    writeSerialised(topic, receipt,
                    MessageType{ ros::message_traits::datatype(msg), ros::message_traits::md5sum(msg),
                                 ros::message_traits::definition(msg) });
  }
  // Closes the bag; returns the number of messages written to it, or throws BagWriteError when the bag could not be
  // written whole.
  std::uint64_t close();

  bool isOpen() const { return open_; }
  const std::string& path() const { return path_; }
  // Sim time up to which every DrumHits window and every audio sample has been received.
  ros::Time hitsCoverage() const { return hits_end_; }
  ros::Time audioCoverage() const;
  // The lowest, over the simulator's sampled streams (joint states, camera images, /tf; not latched topics),
  // of the latest header stamp seen on each.
  ros::Time stampCoverage() const;
  // Whether every tracked stream has reached `until` (the sim publishes its samples at the trial's end too).
  bool covers(const ros::Time& until) const
  {
    return hits_end_ >= until && audioCoverage() >= until && stampCoverage() >= until &&
           (!wait_for_trial_done_ || trial_done_end_ >= until);
  }

private:
  // Views of what the message's traits return, for the time of one write.
  struct MessageType
  {
    std::string_view datatype, md5sum, definition;
  };
  struct Serialised  // a latched topic's last message
  {
    std::string datatype, md5sum, definition;
    std::vector<std::uint8_t> bytes;
  };

  // bytes_ holds the message.
  void writeSerialised(const std::string& topic, const ros::Time& receipt, const MessageType& type);
  void track(const std::string& topic, std::string_view datatype);
  void append(const std::string& topic, const ros::Time& receipt, const MessageType& type,
              const std::vector<std::uint8_t>& bytes);

  std::set<std::string> latched_topics_;
  std::map<std::string, Serialised> latched_;
  std::unique_ptr<BagWriter> bag_;
  bool open_ = false;
  std::string path_, error_;
  std::uint64_t written_ = 0;
  ros::Time hits_end_;
  bool wait_for_trial_done_ = false;
  ros::Time trial_done_end_;  // the latest TrialDone's end
  std::uint64_t audio_end_sample_ = 0;
  std::uint32_t sample_rate_ = 0;
  std::map<std::string, ros::Time> stamped_;  // topic -> latest header stamp
  std::vector<std::uint8_t> bytes_;           // the message being written, serialised
};

}  // namespace drum_recording
