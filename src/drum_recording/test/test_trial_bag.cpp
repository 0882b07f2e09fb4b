#include "drum_recording/trial_bag.h"
#include "shape_shift.h"

#include <drum_msgs/AudioChunk.h>
#include <drum_msgs/DrumHits.h>
#include <drum_msgs/TrialDone.h>
#include <rosbag/view.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/String.h>
#include <tf2_msgs/TFMessage.h>

#include <gtest/gtest.h>

#include <sys/resource.h>
#include <unistd.h>
#include <algorithm>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iterator>

using drum_recording::TrialBag;

namespace
{
drum_msgs::DrumHits window(double start)
{
  drum_msgs::DrumHits w;
  w.window_start = ros::Time(start);
  w.window_end = ros::Time(start + 0.01);
  w.header.stamp = w.window_end;
  return w;
}

drum_msgs::AudioChunk chunk(uint64_t first, std::size_t n)
{
  drum_msgs::AudioChunk a;
  a.sample_rate = 44100;
  a.first_sample = first;
  a.samples.assign(n, 0.25f);
  return a;
}

std::vector<std::string> topicsIn(const std::string& path)
{
  rosbag::Bag bag(path, rosbag::bagmode::Read);
  std::vector<std::string> topics;
  for (const auto& m : rosbag::View(bag))
    topics.push_back(m.getTopic());
  std::sort(topics.begin(), topics.end());  // messages of one time come in no particular order
  return topics;
}

std::string tempPath(const char* name)
{
  return "/tmp/test_trial_bag_" + std::to_string(getpid()) + "_" + name + ".bag";
}
}  // namespace

TEST(TrialBag, WritesOnlyWhileOpenAndRewritesLatchedTopics)
{
  TrialBag bag({ "/tf_static" });
  std_msgs::String tf;
  tf.data = "static";
  bag.write("/tf_static", ros::Time(0), shapeShift(tf));  // before any bag: cached, not written
  bag.write("/drum/hits", ros::Time(1), shapeShift(window(0.0)));
  EXPECT_FALSE(bag.isOpen());

  const std::string first = tempPath("first"), second = tempPath("second");
  bag.open(first, ros::Time(1));
  bag.write("/drum/hits", ros::Time(1), shapeShift(window(0.01)));
  EXPECT_EQ(bag.close(), 2u);
  bag.open(second, ros::Time(2));
  EXPECT_EQ(bag.close(), 1u);
  EXPECT_EQ(topicsIn(first), (std::vector<std::string>{ "/drum/hits", "/tf_static" }));
  EXPECT_EQ(topicsIn(second), (std::vector<std::string>{ "/tf_static" }));
  std::remove(first.c_str());
  std::remove(second.c_str());
}

// One trial's messages, typed (as a recorder in their publishers' process takes them) or as ShapeShifters.
template <typename AsReceived>
void recordTrial(TrialBag& bag, const std::string& path, AsReceived received)
{
  tf2_msgs::TFMessage fixed;
  fixed.transforms.resize(1);
  fixed.transforms[0].child_frame_id = "drum_SD";
  bag.write("/tf_static", ros::Time(0), received(fixed));
  bag.open(path, ros::Time(1));
  sensor_msgs::JointState state;
  state.name = { "left_s0" };
  state.position = { 0.5 };
  for (int i = 0; i < 3; ++i)
  {
    state.header.stamp = ros::Time(1 + 0.01 * i);
    bag.write("/joint_states", state.header.stamp, received(state));
    bag.write("/drum/hits", state.header.stamp, received(window(1 + 0.01 * i)));
    bag.write("/drum/audio", state.header.stamp, received(chunk(44100 + 441 * i, 441)));
  }
}

TEST(TrialBag, ATypedMessageIsWrittenAndTrackedAsItsShapeShifterIs)
{
  const std::string typed = tempPath("typed"), shifted = tempPath("shifted");
  TrialBag as_typed({ "/tf_static" }), as_shifted({ "/tf_static" });
  recordTrial(as_typed, typed, [](const auto& msg) { return msg; });
  recordTrial(as_shifted, shifted, [](const auto& msg) { return shapeShift(msg); });
  EXPECT_EQ(as_typed.hitsCoverage(), ros::Time(1.03));
  EXPECT_EQ(as_typed.audioCoverage(), as_shifted.audioCoverage());
  EXPECT_EQ(as_typed.stampCoverage(), ros::Time(1.02));
  EXPECT_EQ(as_typed.stampCoverage(), as_shifted.stampCoverage());
  EXPECT_EQ(as_typed.close(), 10u);
  EXPECT_EQ(as_shifted.close(), 10u);
  std::ifstream a(typed, std::ios::binary), b(shifted, std::ios::binary);
  const std::string bytes_a{ std::istreambuf_iterator<char>(a), {} }, bytes_b{ std::istreambuf_iterator<char>(b), {} };
  EXPECT_GT(bytes_a.size(), 4117u);
  EXPECT_TRUE(bytes_a == bytes_b);
  std::remove(typed.c_str());
  std::remove(shifted.c_str());
}

TEST(TrialBag, AHeaderSeqIsWrittenAsRoscppWouldHaveWrittenIt)
{
  const std::string path = tempPath("seq");
  TrialBag bag({});
  bag.open(path, ros::Time(1));
  sensor_msgs::JointState state;
  state.header.seq = 3;
  bag.write("/joint_states", ros::Time(1), state, 7u);
  bag.write("/joint_states", ros::Time(2), state);  // no seq given: the message's own
  tf2_msgs::TFMessage tf;
  tf.transforms.resize(1);
  tf.transforms[0].header.seq = 5;
  bag.write("/tf", ros::Time(3), tf, 9u);  // a TFMessage has no header of its own: nothing to number
  bag.close();
  rosbag::Bag read(path, rosbag::bagmode::Read);
  std::vector<uint32_t> seqs;
  for (const auto& m : rosbag::View(read))
    if (const auto s = m.instantiate<sensor_msgs::JointState>())
      seqs.push_back(s->header.seq);
    else if (const auto t = m.instantiate<tf2_msgs::TFMessage>())
      seqs.push_back(t->transforms.at(0).header.seq);
  EXPECT_EQ(seqs, (std::vector<uint32_t>{ 7, 3, 5 }));
  std::remove(path.c_str());
}

TEST(TrialBag, CoverageFollowsHitsWindowsAndAudioSamples)
{
  TrialBag bag({});
  const ros::Time end(0.02);
  EXPECT_FALSE(bag.covers(end));
  bag.write("/drum/hits", ros::Time(0), shapeShift(window(0.0)));
  bag.write("/drum/hits", ros::Time(0), shapeShift(window(0.01)));
  EXPECT_EQ(bag.hitsCoverage(), end);
  bag.write("/drum/audio", ros::Time(0), shapeShift(chunk(0, 441)));
  EXPECT_FALSE(bag.covers(end));  // the audio reaches only 10 ms
  bag.write("/drum/audio", ros::Time(0), shapeShift(chunk(441, 441)));
  EXPECT_EQ(bag.audioCoverage(), end);
  EXPECT_TRUE(bag.covers(end));
  sensor_msgs::JointState state;
  state.header.stamp = ros::Time(0.015);
  bag.write("/joint_states", ros::Time(0), shapeShift(state));
  EXPECT_FALSE(bag.covers(end));  // a joint state of the trial's end is still to come
  state.header.stamp = end;
  bag.write("/joint_states", ros::Time(0), shapeShift(state));
  EXPECT_TRUE(bag.covers(end));
}

TEST(TrialBag, CoverageReadsTheStampsOfEveryStreamPastItsFrameIds)
{
  TrialBag bag({ "/tf_static" });
  const ros::Time end(3.5);
  drum_msgs::DrumHits hits = window(3.49);
  hits.header.frame_id = "base";
  bag.write("/drum/hits", ros::Time(0), shapeShift(hits));
  drum_msgs::AudioChunk audio = chunk(44100 * 3, 44100 / 2);
  audio.header.frame_id = "a frame id of some length";
  bag.write("/drum/audio", ros::Time(0), shapeShift(audio));
  EXPECT_EQ(bag.hitsCoverage(), end);
  EXPECT_EQ(bag.audioCoverage(), end);
  sensor_msgs::Image image;
  image.header.frame_id = "head_camera_optical";
  image.header.stamp = ros::Time(3.48);
  image.data.assign(64 * 64 * 3, 7);
  bag.write("/head_camera/image_raw", ros::Time(0), shapeShift(image));
  tf2_msgs::TFMessage tf;
  tf.transforms.resize(2);
  tf.transforms[0].header.frame_id = "base";
  tf.transforms[0].header.stamp = end;
  tf.transforms[1].header.stamp = ros::Time(9.0);
  bag.write("/tf", ros::Time(0), shapeShift(tf));
  bag.write("/tf_static", ros::Time(0), shapeShift(tf));  // latched: not a sampled stream
  EXPECT_EQ(bag.stampCoverage(), ros::Time(3.48));        // the image is the lowest
  EXPECT_FALSE(bag.covers(end));
  image.header.stamp = end;
  bag.write("/head_camera/image_raw", ros::Time(0), shapeShift(image));
  EXPECT_EQ(bag.stampCoverage(), end);
  EXPECT_TRUE(bag.covers(end));
}

TEST(TrialBag, WithTrialDoneATrialIsCoveredOnlyOnceItsTrialDoneHasCome)
{
  TrialBag bag({}, true);
  const ros::Time end(0.01);
  bag.write("/drum/hits", ros::Time(0), shapeShift(window(0.0)));
  bag.write("/drum/audio", ros::Time(0), shapeShift(chunk(0, 441)));
  EXPECT_FALSE(bag.covers(end));  // the simulator's last messages of the trial may still be on their way
  drum_msgs::TrialDone done;
  done.header.frame_id = "any";
  done.start = ros::Time(0.0);
  done.end = end;
  done.ok = true;
  bag.write("/drum_sim/trial_done", ros::Time(0), shapeShift(done));
  EXPECT_TRUE(bag.covers(end));
}

TEST(TrialBag, UnwritablePathThrows)
{
  TrialBag bag({});
  EXPECT_THROW(bag.open("/nonexistent/dir/x.bag", ros::Time(1)), drum_recording::BagWriteError);
  EXPECT_FALSE(bag.isOpen());
}

TEST(TrialBag, ABagThatCannotBeWrittenWholeFailsItsCloseNamingIt)
{
  // A file size limit stands for a full disk: the header fits, the trial's chunk does not.
  rlimit before{};
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &before), 0);
  const auto previous_handler = std::signal(SIGXFSZ, SIG_IGN);
  rlimit limit = before;
  limit.rlim_cur = 8192;
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &limit), 0);
  const std::string path = tempPath("full");
  TrialBag bag({});
  bag.open(path, ros::Time(1));
  sensor_msgs::Image image;
  image.data.assign(4096, 7);
  for (int i = 0; i < 4; ++i)
    bag.write("/head_camera/image_raw", ros::Time(1 + i), shapeShift(image));
  try
  {
    bag.close();
    ADD_FAILURE() << "close() did not throw";
  }
  catch (const drum_recording::BagWriteError& e)
  {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  EXPECT_FALSE(bag.isOpen());
  setrlimit(RLIMIT_FSIZE, &before);
  std::signal(SIGXFSZ, previous_handler);
  std::remove(path.c_str());
}
