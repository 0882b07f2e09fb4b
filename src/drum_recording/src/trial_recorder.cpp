// TrialRecorder: one long-lived recorder for many trials (no process start per trial), the ROS glue behind the
// stand-alone trial_recorder and the nodelet drum_recording/TrialRecorderNodelet. It subscribes to its topics
// once; ~start opens a new bag, ~stop closes it once /drum/hits and /drum/audio cover the trial's end.
#include "drum_recording/trial_recorder.h"

#include "drum_recording/trial_bag.h"

#include <drum_description/ros_batched_queue.h>

#include <drum_msgs/AudioChunk.h>
#include <drum_msgs/DrumHits.h>
#include <drum_msgs/StartRecording.h>
#include <drum_msgs/StopRecording.h>
#include <drum_msgs/TrialDone.h>
#include <ros/callback_queue.h>
#include <ros/publication.h>
#include <ros/ros.h>
#include <ros/topic_manager.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <tf2_msgs/TFMessage.h>
#include <topic_tools/shape_shifter.h>

#include <pthread.h>

#include <atomic>
#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>
#include <vector>

namespace drum_recording
{

class TrialRecorder::Impl
{
public:
  Impl(ros::NodeHandle nh, ros::NodeHandle pnh)
    : topics_(readTopics(pnh, "topics", true))
    , bag_(readTopics(pnh, "latched_topics", false), topics_.count(nh.resolveName("/drum_sim/trial_done")) > 0)
  {
    pnh.param("grace", grace_s_, grace_s_);
    if (!(grace_s_ >= 0.0))
      throw std::invalid_argument("the parameter " + pnh.resolveName("grace") + " must be 0 or more seconds");
    // Queues and threads of its own, one for the messages and one for the services: ~stop waits while messages keep
    // arriving, and on a shared thread it would hold them up (in a nodelet manager, the synth's too, whose audio it
    // waits for).
    nh.setCallbackQueue(messages_.queue());
    pnh.setCallbackQueue(&services_);
    // A topic that a nodelet of this process already publishes, in a type the recorder knows, is taken in that type:
    // roscpp then hands the message over as it is. Taken as a ShapeShifter (any type), it would be serialised in the
    // publisher's thread and wake roscpp's network thread, for every message.
    for (const std::string& topic : topics_)
    {
      const ros::PublicationPtr own = ros::TopicManager::instance()->lookupPublication(nh.resolveName(topic));
      const auto typed = own ? kTypes.find(own->getDataType()) : kTypes.end();
      const bool as_typed = typed != kTypes.end() && typed->second.md5sum == own->getMD5Sum();
      subscribers_.push_back(as_typed ? (this->*typed->second.subscribe)(nh, topic, own->getSequence())
                                      : subscribe<topic_tools::ShapeShifter>(nh, topic, 0));
      ROS_DEBUG("trial_recorder: %s taken as %s", topic.c_str(), as_typed ? own->getDataType().c_str() : "any type");
    }
    start_ = pnh.advertiseService("start", &Impl::start, this);
    stop_ = pnh.advertiseService("stop", &Impl::stop, this);
    services_thread_ = std::thread([this] {
      pthread_setname_np(pthread_self(), "trial_recorder");  // what a per-thread cost table calls them
      while (running_)
        services_.callAvailable(ros::WallDuration(0.01));
    });
  }

  ~Impl()
  {
    running_ = false;
    services_thread_.join();
    messages_.stop();
  }

  // What ~start and ~stop answer, from any thread.
  drum_msgs::StartRecording::Response open(const std::string& path)
  {
    drum_msgs::StartRecording::Response res;
    std::lock_guard<std::mutex> lock(mutex_);
    try
    {
      bag_.open(path, ros::Time::now());
      res.ok = true;
    }
    catch (const std::exception& e)
    {
      res.ok = false;
      res.message = path + ": cannot open the bag: " + e.what();
    }
    return res;
  }

  drum_msgs::StopRecording::Response close(const ros::Time& until, double timeout_s)
  {
    drum_msgs::StopRecording::Response res;
    const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(timeout_s);
    // Every tracked stream (hits, audio, joint states, images) reaches the trial's end and every message received is
    // written; the grace (config/trial_recorder.yaml) then lets the rest (tf, camera_info, clock), sent before them,
    // arrive over their own connections.
    std::optional<ros::WallTime> grace_end;
    for (;;)
    {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (!bag_.isOpen())
        {
          res.ok = false;
          res.message = "no bag is open";
          return res;
        }
        const bool covered = bag_.covers(until) && messages_.isEmpty();
        if (covered && !grace_end)
          grace_end = ros::WallTime::now() + ros::WallDuration(grace_s_);
        if ((covered && ros::WallTime::now() >= *grace_end) || (!covered && ros::WallTime::now() > deadline))
        {
          res.ok = covered;
          if (!covered)
            res.message = bag_.path() + ": the streams reached only " + std::to_string(bag_.hitsCoverage().toSec()) +
                          " s (hits), " + std::to_string(bag_.audioCoverage().toSec()) + " s (audio) and " +
                          std::to_string(bag_.stampCoverage().toSec()) + " s (joint states, images) of " +
                          std::to_string(until.toSec()) + " s";
          try
          {
            res.messages = bag_.close();
          }
          catch (const BagWriteError& e)
          {
            res.ok = false;
            res.message = e.what();
          }
          return res;
        }
      }
      std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
  }

private:
  // A message handed over in its own type has no header seq: roscpp numbers a publication's messages as it serialises
  // them. The recorder numbers them the same way, from the publication's count when it subscribes (no trial runs
  // before the pipeline is loaded) and one up for each message, all of which it takes; so the bag is the one
  // a recorder in another process would write.
  template <typename M>
  ros::Subscriber subscribe(ros::NodeHandle& nh, const std::string& topic, std::uint32_t first_seq)
  {
    const auto next_seq = std::make_shared<std::uint32_t>(first_seq);
    // queue_size 0: unbounded, so that a simulator far faster than real time never loses a message here.
    return nh.subscribe<M>(topic, 0, [this, topic, next_seq](const boost::shared_ptr<M const>& msg) {
      std::lock_guard<std::mutex> lock(mutex_);
      bag_.write(topic, ros::Time::now(), *msg, (*next_seq)++);  // a ShapeShifter's bytes keep their own seq
    });
  }

  struct KnownType
  {
    std::string md5sum;
    ros::Subscriber (Impl::*subscribe)(ros::NodeHandle&, const std::string&, std::uint32_t);
  };
  template <typename M>
  static std::pair<const std::string, KnownType> known()
  {
    return { ros::message_traits::datatype<M>(), KnownType{ ros::message_traits::md5sum<M>(), &Impl::subscribe<M> } };
  }
  // The types of the topics a trial pipeline publishes, by name.
  inline static const std::map<std::string, KnownType> kTypes = {
    known<rosgraph_msgs::Clock>(),    known<sensor_msgs::JointState>(), known<sensor_msgs::Image>(),
    known<sensor_msgs::CameraInfo>(), known<tf2_msgs::TFMessage>(),     known<drum_msgs::DrumHits>(),
    known<drum_msgs::AudioChunk>(),   known<drum_msgs::TrialDone>(),
  };

  static std::set<std::string> readTopics(const ros::NodeHandle& pnh, const std::string& name, bool required)
  {
    std::vector<std::string> topics;
    if (!pnh.getParam(name, topics) && required)
      throw std::invalid_argument("the parameter " + pnh.resolveName(name) + " (a list of topic names) is missing");
    return { topics.begin(), topics.end() };
  }

  bool start(drum_msgs::StartRecording::Request& req, drum_msgs::StartRecording::Response& res)
  {
    res = open(req.path);
    return true;
  }

  bool stop(drum_msgs::StopRecording::Request& req, drum_msgs::StopRecording::Response& res)
  {
    res = close(req.until, req.timeout);
    return true;
  }

  // First, so that they outlive the subscriptions and services on them. The messages are taken in batches, a
  // millisecond apart.
  drum_description::BatchedQueue messages_{ "trial_recorder" };
  ros::CallbackQueue services_;
  std::mutex mutex_;
  const std::set<std::string> topics_;
  drum_recording::TrialBag bag_;
  std::vector<ros::Subscriber> subscribers_;
  ros::ServiceServer start_, stop_;
  double grace_s_ = 0.02;
  std::atomic<bool> running_{ true };
  std::thread services_thread_;
};

TrialRecorder::TrialRecorder(const ros::NodeHandle& node, const ros::NodeHandle& private_node)
  : impl_(std::make_unique<Impl>(node, private_node))
{
}

TrialRecorder::~TrialRecorder() = default;

drum_msgs::StartRecording::Response TrialRecorder::start(const std::string& path)
{
  return impl_->open(path);
}

drum_msgs::StopRecording::Response TrialRecorder::stop(const ros::Time& until, double timeout_s)
{
  return impl_->close(until, timeout_s);
}

}  // namespace drum_recording
