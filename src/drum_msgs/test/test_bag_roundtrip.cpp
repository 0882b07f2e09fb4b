// Every drum_msgs type survives a rosbag write and read unchanged (C++ generated code).
#include <drum_msgs/AudioChunk.h>
#include <drum_msgs/Beat.h>
#include <drum_msgs/DrumHit.h>
#include <drum_msgs/DrumHits.h>
#include <drum_msgs/Score.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <gtest/gtest.h>

#include <unistd.h>
#include <cstdio>

namespace
{
drum_msgs::Beat beat()
{
  drum_msgs::Beat b;
  b.stamp = ros::Time(1, 250000000);
  b.drum = "SD";
  b.stick = "right";
  b.velocity = 0.75f;
  return b;
}

drum_msgs::DrumHit hit()
{
  drum_msgs::DrumHit h;
  h.stamp = ros::Time(1, 250012345);
  h.drum = "HH";
  h.stick = "left";
  h.speed = 1.8125;
  h.position.x = 0.01;
  h.position.y = -0.02;
  h.position.z = 0.0;
  return h;
}

template <typename T>
T roundTrip(const T& message)
{
  char path[] = "/tmp/drum_msgs_roundtrip_XXXXXX";
  const int fd = mkstemp(path);
  close(fd);
  {
    rosbag::Bag bag(path, rosbag::bagmode::Write);
    bag.write("/topic", ros::Time(1), message);
  }
  rosbag::Bag bag(path, rosbag::bagmode::Read);
  rosbag::View view(bag);
  EXPECT_EQ(view.size(), 1u);
  const auto read = view.begin()->instantiate<T>();
  std::remove(path);
  EXPECT_TRUE(read != nullptr);
  return read ? *read : T();
}
}  // namespace

TEST(BagRoundTrip, Beat)
{
  EXPECT_EQ(roundTrip(beat()), beat());
}

TEST(BagRoundTrip, Score)
{
  drum_msgs::Score s;
  s.header.stamp = ros::Time(0, 1);
  s.header.frame_id = "base";
  s.title = "Basic rock beat";
  s.beats = { beat(), beat() };
  s.beats[1].drum = "T1";
  EXPECT_EQ(roundTrip(s), s);
}

TEST(BagRoundTrip, DrumHit)
{
  EXPECT_EQ(roundTrip(hit()), hit());
}

TEST(BagRoundTrip, DrumHits)
{
  drum_msgs::DrumHits w;
  w.header.stamp = ros::Time(1, 260000000);
  w.window_start = ros::Time(1, 250000000);
  w.window_end = ros::Time(1, 260000000);
  w.hits = { hit() };
  EXPECT_EQ(roundTrip(w), w);
  drum_msgs::DrumHits empty = w;
  empty.hits.clear();
  EXPECT_EQ(roundTrip(empty), empty);
}

TEST(BagRoundTrip, AudioChunk)
{
  drum_msgs::AudioChunk a;
  a.header.stamp = ros::Time(0, 10000000);
  a.sample_rate = 44100;
  a.first_sample = 441;
  a.samples = { 0.0f, 0.5f, -1.0f, 1.0f, 1e-7f };
  EXPECT_EQ(roundTrip(a), a);
}
