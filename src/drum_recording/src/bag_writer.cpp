#include "drum_recording/bag_writer.h"

#include <rosbag/constants.h>

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace drum_recording
{
namespace
{
const std::string kVersionLine = "#ROSBAG V" + rosbag::VERSION + "\n";

void appendBytes(std::vector<std::uint8_t>& out, const void* data, std::size_t size)
{
  const auto* bytes = static_cast<const std::uint8_t*>(data);
  out.insert(out.end(), bytes, bytes + size);
}

template <typename T>
void appendValue(std::vector<std::uint8_t>& out, const T& value)
{
  appendBytes(out, &value, sizeof(T));  // ROS 1 bags are little-endian, as is every machine this builds for
}

void appendTime(std::vector<std::uint8_t>& out, const ros::Time& t)
{
  appendValue(out, t.sec);
  appendValue(out, t.nsec);
}

// A record header (or a connection's header): its byte length, then `name=value` fields, each after its own length.
// rosbag keeps the fields in a std::map, so callers add them in name order for the same bytes.
class Header
{
public:
  explicit Header(std::vector<std::uint8_t>& out) : out_(out), start_(out.size())
  {
    appendValue<std::uint32_t>(out_, 0);
  }
  ~Header()
  {
    const auto size = static_cast<std::uint32_t>(out_.size() - start_ - 4);
    std::memcpy(out_.data() + start_, &size, 4);
  }
  Header& field(const std::string& name, const void* value, std::size_t size)
  {
    appendValue(out_, static_cast<std::uint32_t>(name.size() + 1 + size));
    appendBytes(out_, name.data(), name.size());
    out_.push_back(rosbag::FIELD_DELIM);
    appendBytes(out_, value, size);
    return *this;
  }
  template <typename T>
  Header& field(const std::string& name, const T& value)
  {
    return field(name, &value, sizeof(T));
  }
  Header& field(const std::string& name, const std::string& value) { return field(name, value.data(), value.size()); }
  Header& field(const std::string& name, const ros::Time& t)
  {
    const std::uint32_t both[2] = { t.sec, t.nsec };
    return field(name, both, sizeof(both));
  }

private:
  std::vector<std::uint8_t>& out_;
  std::size_t start_;
};
}  // namespace

BagWriter::BagWriter(const std::string& path, std::uint32_t chunk_threshold)
  : path_(path)
  , chunk_threshold_(chunk_threshold)
{
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd_ < 0)
    fail("cannot create it");
  chunk_.reserve(chunk_threshold_ + 64 * 1024);
  writeFileHeader(0);
}

BagWriter::~BagWriter()
{
  try
  {
    close();
  }
  catch (const BagWriteError&)
  {
    if (fd_ >= 0)
      ::close(fd_);
  }
}

void BagWriter::fail(const std::string& what) const
{
  throw BagWriteError(path_ + ": " + what + ": " + std::strerror(errno));
}

std::uint8_t* BagWriter::reserveMessage(const std::string& topic, const ros::Time& time, std::string_view datatype,
                                        std::string_view md5sum, std::string_view definition, std::uint32_t size)
{
  if (fd_ < 0)
    throw BagWriteError(path_ + ": the bag is closed");
  if (time < ros::TIME_MIN)
    throw std::invalid_argument(path_ + ": a message on " + topic + " at a time before ros::TIME_MIN");
  if (!chunk_open_)
  {
    chunks_.push_back(ChunkInfo{ offset_, time, time, {} });
    chunk_open_ = true;
  }
  auto found = connection_of_topic_.find(topic);
  if (found == connection_of_topic_.end())
  {
    found = connection_of_topic_.emplace(topic, static_cast<std::uint32_t>(connections_.size())).first;
    connections_.push_back(Connection{ topic, std::string(datatype), std::string(md5sum), std::string(definition) });
    appendConnection(chunk_, found->second);
  }
  const std::uint32_t id = found->second;
  ChunkInfo& chunk = chunks_.back();
  chunk_index_[id].push_back(IndexEntry{ time, static_cast<std::uint32_t>(chunk_.size()) });
  ++chunk.counts[id];
  if (time > chunk.end)
    chunk.end = time;
  else if (time < chunk.start)
    chunk.start = time;

  Header(chunk_)
      .field(rosbag::CONNECTION_FIELD_NAME, id)
      .field(rosbag::OP_FIELD_NAME, rosbag::OP_MSG_DATA)
      .field(rosbag::TIME_FIELD_NAME, time);
  appendValue(chunk_, size);
  const std::size_t start = chunk_.size();
  chunk_.resize(start + size);
  return chunk_.data() + start;
}

void BagWriter::writeSerialised(const std::string& topic, const ros::Time& time, std::string_view datatype,
                                std::string_view md5sum, std::string_view definition, const std::uint8_t* data,
                                std::uint32_t size)
{
  std::memcpy(reserveMessage(topic, time, datatype, md5sum, definition, size), data, size);
  endMessage();
}

void BagWriter::endMessage()
{
  if (chunk_.size() > chunk_threshold_)
    writeChunk();
}

void BagWriter::appendConnection(std::vector<std::uint8_t>& out, std::uint32_t id) const
{
  const Connection& c = connections_[id];
  Header(out)
      .field(rosbag::CONNECTION_FIELD_NAME, id)
      .field(rosbag::OP_FIELD_NAME, rosbag::OP_CONNECTION)
      .field(rosbag::TOPIC_FIELD_NAME, c.topic);
  // The record's data is the connection header rosbag makes for a message without one.
  Header(out).field("md5sum", c.md5sum).field("message_definition", c.definition).field("type", c.datatype);
}

void BagWriter::writeChunk()
{
  scratch_.clear();
  const auto size = static_cast<std::uint32_t>(chunk_.size());
  Header(scratch_)
      .field(rosbag::COMPRESSION_FIELD_NAME, rosbag::COMPRESSION_NONE)
      .field(rosbag::OP_FIELD_NAME, rosbag::OP_CHUNK)
      .field(rosbag::SIZE_FIELD_NAME, size);
  appendValue(scratch_, size);
  const std::size_t chunk_header = scratch_.size();
  for (auto& [id, entries] : chunk_index_)
  {
    // rosbag's index is a multiset by time: equal times keep the order they came in.
    std::stable_sort(entries.begin(), entries.end(),
                     [](const IndexEntry& a, const IndexEntry& b) { return a.time < b.time; });
    const auto count = static_cast<std::uint32_t>(entries.size());
    Header(scratch_)
        .field(rosbag::CONNECTION_FIELD_NAME, id)
        .field(rosbag::COUNT_FIELD_NAME, count)
        .field(rosbag::OP_FIELD_NAME, rosbag::OP_INDEX_DATA)
        .field(rosbag::VER_FIELD_NAME, rosbag::INDEX_VERSION);
    appendValue(scratch_, 12 * count);
    for (const IndexEntry& e : entries)
    {
      appendTime(scratch_, e.time);
      appendValue(scratch_, e.offset);
    }
  }
  writeAt(offset_, scratch_.data(), chunk_header, "cannot write a chunk");
  writeAt(offset_, chunk_.data(), chunk_.size(), "cannot write a chunk");
  writeAt(offset_, scratch_.data() + chunk_header, scratch_.size() - chunk_header, "cannot write a chunk's index");
  chunk_open_ = false;
  chunk_.clear();
  chunk_index_.clear();
}

void BagWriter::writeAt(std::uint64_t& position, const std::uint8_t* data, std::size_t size, const char* what)
{
  for (std::size_t done = 0; done < size;)
  {
    const ssize_t n = ::pwrite(fd_, data + done, size - done, static_cast<off_t>(position + done));
    if (n < 0 && errno != EINTR)
      fail(what);
    done += n > 0 ? static_cast<std::size_t>(n) : 0;
  }
  position += size;
}

void BagWriter::writeFileHeader(std::uint64_t index_position)
{
  std::vector<std::uint8_t> bytes;
  appendBytes(bytes, kVersionLine.data(), kVersionLine.size());
  Header(bytes)
      .field(rosbag::CHUNK_COUNT_FIELD_NAME, static_cast<std::uint32_t>(chunks_.size()))
      .field(rosbag::CONNECTION_COUNT_FIELD_NAME, static_cast<std::uint32_t>(connections_.size()))
      .field(rosbag::INDEX_POS_FIELD_NAME, index_position)
      .field(rosbag::OP_FIELD_NAME, rosbag::OP_FILE_HEADER);
  // rosbag pads the header record's data with spaces to a fixed size, so that it can be rewritten in place.
  const auto header_size = static_cast<std::uint32_t>(bytes.size() - kVersionLine.size() - 4);
  const std::uint32_t padding = header_size < rosbag::FILE_HEADER_LENGTH ? rosbag::FILE_HEADER_LENGTH - header_size : 0;
  appendValue(bytes, padding);
  bytes.resize(bytes.size() + padding, ' ');
  std::uint64_t position = 0;
  writeAt(position, bytes.data(), bytes.size(), "cannot write its header");
  offset_ = std::max(offset_, position);
}

void BagWriter::close()
{
  if (fd_ < 0)
    return;
  if (chunk_open_)
    writeChunk();
  scratch_.clear();
  for (std::uint32_t id = 0; id < connections_.size(); ++id)
    appendConnection(scratch_, id);
  for (const ChunkInfo& chunk : chunks_)
  {
    const auto count = static_cast<std::uint32_t>(chunk.counts.size());
    Header(scratch_)
        .field(rosbag::CHUNK_POS_FIELD_NAME, chunk.position)
        .field(rosbag::COUNT_FIELD_NAME, count)
        .field(rosbag::END_TIME_FIELD_NAME, chunk.end)
        .field(rosbag::OP_FIELD_NAME, rosbag::OP_CHUNK_INFO)
        .field(rosbag::START_TIME_FIELD_NAME, chunk.start)
        .field(rosbag::VER_FIELD_NAME, rosbag::CHUNK_INFO_VERSION);
    appendValue(scratch_, 8 * count);
    for (const auto& [id, n] : chunk.counts)
    {
      appendValue(scratch_, id);
      appendValue(scratch_, n);
    }
  }
  const std::uint64_t index_position = offset_;
  writeAt(offset_, scratch_.data(), scratch_.size(), "cannot write its index");
  writeFileHeader(index_position);
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0)
    fail("cannot close it");
}

}  // namespace drum_recording
