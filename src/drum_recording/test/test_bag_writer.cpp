#include "drum_recording/bag_writer.h"
#include "shape_shift.h"

#include <rosbag/bag.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/String.h>
#include <tf2_msgs/TFMessage.h>
#include <topic_tools/shape_shifter.h>

#include <gtest/gtest.h>

#include <unistd.h>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>

using drum_recording::BagWriteError;
using drum_recording::BagWriter;

namespace
{
std::string tempPath(const char* name)
{
  return "/tmp/test_bag_writer_" + std::to_string(getpid()) + "_" + name + ".bag";
}

std::string contents(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  return { std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>() };
}

// Writes the same messages to any writer with a write(topic, time, message): joint states, images large enough to
// fill several chunks of `threshold`, strings, and a TF message as a ShapeShifter (as the recorder has them); times
// that repeat and go back; a topic that first comes in a later chunk.
template <typename Write>
void writeMessages(Write write)
{
  sensor_msgs::JointState joints;
  joints.name = { "left_s0", "left_s1", "right_w2" };
  sensor_msgs::Image image;
  image.encoding = "rgb8";
  image.width = image.height = 64;
  image.step = 192;
  tf2_msgs::TFMessage tf;
  tf.transforms.resize(2);
  tf.transforms[0].child_frame_id = "left_hand";
  std_msgs::String text;
  for (int i = 0; i < 60; ++i)
  {
    const ros::Time t(1.0 + 0.01 * (i - (i % 7 == 3 ? 5 : 0)));  // now and then, back 50 ms
    joints.header.stamp = t;
    joints.position = { 0.1 * i, -0.2, 0.3 };
    write("/joint_states", t, joints);
    write("/joint_states", t, joints);  // the same time twice
    if (i % 3 == 0)
    {
      image.header.stamp = t;
      image.data.assign(64 * 64 * 3, static_cast<uint8_t>(i));
      write("/head_camera/image_raw", t, image);
    }
    tf.transforms[1].transform.translation.x = i;
    write("/tf", t, shapeShift(tf));
    if (i > 40)
    {
      text.data = "message " + std::to_string(i);
      write("/late", t, text);
    }
  }
}

struct Rosbag
{
  rosbag::Bag& bag;
  template <typename M>
  void operator()(const std::string& topic, const ros::Time& t, const M& msg) const
  {
    bag.write(topic, t, msg);
  }
};

struct Ours
{
  BagWriter& bag;
  template <typename M>
  void operator()(const std::string& topic, const ros::Time& t, const M& msg) const
  {
    bag.write(topic, t, msg);
  }
};

// The first byte where two files differ, for a readable failure.
std::string firstDifference(const std::string& a, const std::string& b)
{
  std::size_t i = 0;
  while (i < a.size() && i < b.size() && a[i] == b[i])
    ++i;
  return "sizes " + std::to_string(a.size()) + " and " + std::to_string(b.size()) + ", first difference at byte " +
         std::to_string(i);
}

// rosbag's file and ours, byte for byte; both removed. Returns rosbag's size.
std::size_t expectTheSameFile(const std::string& theirs, const std::string& ours)
{
  const std::string expected = contents(theirs), written = contents(ours);
  EXPECT_TRUE(expected == written) << firstDifference(expected, written);
  std::remove(theirs.c_str());
  std::remove(ours.c_str());
  return expected.size();
}

// What BagWriter throws when it opens `path`; empty when it does not.
std::string openingError(const std::string& path)
{
  try
  {
    BagWriter bag(path);
  }
  catch (const BagWriteError& e)
  {
    return e.what();
  }
  ADD_FAILURE() << path << ": no error";
  return "";
}
}  // namespace

TEST(BagWriter, WritesTheBytesRosbagWritesOverSeveralChunks)
{
  const std::string theirs = tempPath("rosbag"), ours = tempPath("ours");
  {
    rosbag::Bag bag(theirs, rosbag::bagmode::Write);
    bag.setChunkThreshold(30000);
    writeMessages(Rosbag{ bag });
  }
  {
    BagWriter bag(ours, 30000);
    writeMessages(Ours{ bag });
    bag.close();
  }
  EXPECT_GT(expectTheSameFile(theirs, ours), 4 * 30000u);
}

TEST(BagWriter, WritesTheBytesRosbagWritesInOneChunk)
{
  const std::string theirs = tempPath("rosbag1"), ours = tempPath("ours1");
  {
    rosbag::Bag bag(theirs, rosbag::bagmode::Write);
    writeMessages(Rosbag{ bag });
  }
  {
    BagWriter bag(ours);
    writeMessages(Ours{ bag });
  }  // closed by its destructor
  expectTheSameFile(theirs, ours);
}

TEST(BagWriter, AnEmptyBagIsRosbagsEmptyBag)
{
  const std::string theirs = tempPath("rosbag_empty"), ours = tempPath("ours_empty");
  {
    rosbag::Bag bag(theirs, rosbag::bagmode::Write);
  }
  BagWriter(ours).close();
  expectTheSameFile(theirs, ours);
}

TEST(BagWriter, APathThatCannotBeCreatedIsNamed)
{
  EXPECT_NE(openingError("/nonexistent/dir/x.bag").find("/nonexistent/dir/x.bag: cannot create it: No such file"),
            std::string::npos);
}

TEST(BagWriter, AFullDeviceIsNamed)
{
  EXPECT_NE(openingError("/dev/full").find("/dev/full: cannot write its header: No space"), std::string::npos);
}

TEST(BagWriter, AMessageBeforeTheBagsFirstTimeIsRefused)
{
  const std::string path = tempPath("early");
  BagWriter bag(path);
  EXPECT_THROW(bag.write("/x", ros::Time(0, 0), std_msgs::String()), std::invalid_argument);
  bag.close();
  std::remove(path.c_str());
}
