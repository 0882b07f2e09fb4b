// BagWriter: writes a ROS bag (format 2.0, uncompressed chunks) with the same bytes rosbag::Bag writes for the same
// messages, but keeps each chunk in memory and writes it whole. rosbag::Bag seeks to the end of its file before and
// after every message, and each seek costs a flush, a stat, a seek and a read: about seven system calls a message,
// which was most of a recorder's CPU time. Here a chunk (768 KiB by default, as rosbag's) costs one write. Needs no
// ROS master.
#pragma once

#include <ros/message_traits.h>
#include <ros/serialization.h>
#include <ros/time.h>

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace drum_recording
{

// An I/O failure, naming the bag's path and the system's reason.
class BagWriteError : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

class BagWriter
{
public:
  // Creates (or truncates) the file at `path`; throws BagWriteError when it cannot. A chunk is written once it holds
  // more than chunk_threshold bytes (rosbag::Bag's setChunkThreshold).
  explicit BagWriter(const std::string& path, std::uint32_t chunk_threshold = 768 * 1024);
  // Closes the bag if close() was not called; an error then is lost, so call close().
  ~BagWriter();
  BagWriter(const BagWriter&) = delete;
  BagWriter& operator=(const BagWriter&) = delete;

  // Adds a message of any type with ROS 1 message traits (typed messages, topic_tools::ShapeShifter) at `time`,
  // which must not be before ros::TIME_MIN. Throws BagWriteError when a chunk cannot be written.
  template <typename M>
  void write(const std::string& topic, const ros::Time& time, const M& msg)
  {
    const std::uint32_t size = ros::serialization::serializationLength(msg);
    ros::serialization::OStream out(
        reserveMessage(topic, time, ros::message_traits::datatype(msg), ros::message_traits::md5sum(msg),
                       ros::message_traits::definition(msg), size),
        size);
    ros::serialization::serialize(out, msg);
    endMessage();
  }

  // Adds a message already serialised (ROS 1), of the type named by datatype, md5sum and definition.
  void writeSerialised(const std::string& topic, const ros::Time& time, std::string_view datatype,
                       std::string_view md5sum, std::string_view definition, const std::uint8_t* data,
                       std::uint32_t size);

  // Writes what is left, the index and the header; throws BagWriteError. Later calls do nothing.
  void close();

private:
  struct Connection
  {
    std::string topic, datatype, md5sum, definition;
  };
  struct IndexEntry
  {
    ros::Time time;
    std::uint32_t offset;  // in the chunk's data
  };
  struct ChunkInfo
  {
    std::uint64_t position;
    ros::Time start, end;
    std::map<std::uint32_t, std::uint32_t> counts;  // connection id -> messages in the chunk
  };

  // Starts a message's record (and its chunk, and its connection's record when new) and returns where its `size`
  // serialised bytes go.
  std::uint8_t* reserveMessage(const std::string& topic, const ros::Time& time, std::string_view datatype,
                               std::string_view md5sum, std::string_view definition, std::uint32_t size);
  void endMessage();
  void writeChunk();
  void appendConnection(std::vector<std::uint8_t>& out, std::uint32_t id) const;
  // Writes `size` bytes at `position` and moves it past them.
  void writeAt(std::uint64_t& position, const std::uint8_t* data, std::size_t size, const char* what);
  // The version line and the header record, at the start of the file (rosbag rewrites it once the index is written).
  void writeFileHeader(std::uint64_t index_position);
  [[noreturn]] void fail(const std::string& what) const;

  std::string path_;
  int fd_ = -1;
  std::uint32_t chunk_threshold_;
  std::uint64_t offset_ = 0;  // the file's size so far
  std::vector<Connection> connections_;
  std::map<std::string, std::uint32_t> connection_of_topic_;
  std::vector<ChunkInfo> chunks_;
  bool chunk_open_ = false;
  std::vector<std::uint8_t> chunk_;  // the open chunk's data
  std::map<std::uint32_t, std::vector<IndexEntry>> chunk_index_;
  std::vector<std::uint8_t> scratch_;  // records around a chunk's data, and the bag's index
};

}  // namespace drum_recording
