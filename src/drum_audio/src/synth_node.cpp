// SynthNode: /drum/hits -> /drum/audio, the ROS glue behind the stand-alone drum_synth and the nodelet
// drum_audio/SynthNodelet. Wiring only: the synthesis is drum_audio::DrumSynth.
//
// Every DrumHits window becomes the AudioChunk of exactly its span of sim time, [round(start*sr),
// round(end*sr)), so a hit at time t starts at sample round(t*sr) of a gap-free stream. Time comes only
// from the windows' stamps, never from a clock.
//
// Windows that do not tile (an error upstream, logged loudly):
// - a gap (the window starts after the previous one ended): the missing span is filled with the synth's
//   own output (what was ringing, and the noise floor) and published as a chunk of its own, so the audio
//   stays gap-free and every later onset stays at its exact sample;
// - a window that starts before the previous one ended (time went back: a restarted simulator, a looped
//   bag): the stream restarts at the new window, silent, as a fresh node would start there.
#include "drum_audio/synth_node.h"
#include "drum_description/ros_parameters.h"

#include "drum_audio/drum_synth.h"
#include "drum_audio/timebase.h"
#include "drum_description/ros_connections.h"

#include <drum_msgs/AudioChunk.h>
#include <drum_msgs/DrumHits.h>
#include <drum_msgs/TrialDone.h>
#include <ros/ros.h>

#include <climits>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace
{

// A problem that repeats every window is logged the first few times and then every 1000th (counted, not
// timed: the node keeps no clock).
class Occurrences
{
public:
  bool shouldLog() { return ++count_ <= 5 || count_ % 1000 == 0; }
  unsigned long count() const { return count_; }

private:
  unsigned long count_ = 0;
};

}  // namespace

namespace drum_audio
{

class SynthNode::Impl
{
public:
  Impl(const ros::NodeHandle& node, const ros::NodeHandle& private_node) : nh_(node), pnh_(private_node)
  {
    // Searched upwards from the node's own namespace, as robot_description is (a nodelet's public handle in "/"
    // cannot search).
    std::string kit_key, kit_text;
    if (!pnh_.searchParam("kit_description", kit_key) || !pnh_.getParam(kit_key, kit_text))
      throw drum_audio::SynthError("the parameter kit_description is not set (description.launch loads it)");
    const auto kit = drum_description::Kit::fromString(kit_text, "kit_description");
    // Every private parameter in one call to the master: one call each, and a check that each is set, made 26.
    const drum_description::Parameters own = drum_description::readAllParameters(pnh_);
    const auto config = readConfig(own);
    synth_ = std::make_unique<drum_audio::DrumSynth>(kit, config);
    pub_ = nh_.advertise<drum_msgs::AudioChunk>("drum/audio", 1000);
    for (const std::string& node : own.texts("wait_for_nodes"))
      wait_for_nodes_.push_back(ros::names::resolve(node));
    // The simulator waits for this node to subscribe before it lets time run: subscribed only once the nodes that
    // record its audio are connected, the synth then loses none of the first chunks.
    if (wait_for_nodes_.empty())
      subscribeToSimulator();
    else
      connection_check_ = nh_.createWallTimer(ros::WallDuration(0.02), [this](const ros::WallTimerEvent&) {
        if (!drum_description::everySubscriberConnected({ &pub_ }, wait_for_nodes_))
        {
          ROS_INFO_THROTTLE(5.0, "drum_synth: waiting for %s to be connected to %s",
                            pnh_.resolveName("wait_for_nodes").c_str(), pub_.getTopic().c_str());
          return;
        }
        connection_check_.stop();
        subscribeToSimulator();
      });
    ROS_INFO("drum_synth: %zu drums at %u Hz, noise floor %g RMS, seed %llu", synth_->drumCount(), synth_->sampleRate(),
             config.noise_level, static_cast<unsigned long long>(config.seed));
  }

private:
  void subscribeToSimulator()
  {
    // A deep queue: the simulator runs much faster than real time, and a dropped window would be a gap.
    sub_ = nh_.subscribe("drum/hits", 10000, &Impl::onHits, this, ros::TransportHints().tcpNoDelay());
    // Each trial's audio starts afresh (silence, noise from its own origin), so that it depends on the trial
    // alone and not on the trials a long-lived simulator ran before it.
    done_sub_ = nh_.subscribe("drum_sim/trial_done", 100, &Impl::onTrialDone, this);
  }

  static drum_audio::SynthConfig readConfig(const drum_description::Parameters& own)
  {
    drum_audio::SynthConfig c;
    c.sample_rate = static_cast<std::uint32_t>(own.integer("sample_rate", static_cast<int>(c.sample_rate), 1, INT_MAX));
    c.seed = static_cast<std::uint64_t>(own.integer("seed", static_cast<int>(c.seed), 0, INT_MAX));
    const auto number = [&](const char* name, double& value) { value = own.number(name, value, -INFINITY, INFINITY); };
    number("noise_level", c.noise_level);
    number("reference_speed", c.reference_speed);
    number("loudness_exponent", c.loudness_exponent);
    number("max_level", c.max_level);
    number("master_gain", c.master_gain);
    number("limiter_threshold", c.limiter_threshold);
    number("limiter_release_s", c.limiter_release_s);
    number("strike_radius", c.strike_radius);
    number("silence_db", c.silence_db);
    c.sample_dir = own.text("sample_dir", c.sample_dir);
    c.validate("drum_synth private parameters");
    return c;
  }

  void publish(std::uint64_t first, std::uint64_t count)
  {
    const auto chunk = boost::make_shared<drum_msgs::AudioChunk>();
    chunk->sample_rate = synth_->sampleRate();
    chunk->first_sample = first;
    chunk->header.stamp.fromNSec(drum_audio::nanosAtSample(first, chunk->sample_rate));
    chunk->samples.resize(count);
    synth_->render(chunk->samples.data(), count);
    pub_.publish(chunk);
  }

  void onTrialDone(const drum_msgs::TrialDone::ConstPtr& msg)
  {
    if (!msg->ok)
      return;
    next_trial_sample_ = drum_audio::sampleAtNanos(msg->end.toNSec(), synth_->sampleRate());
    if (synth_->position() > *next_trial_sample_)
      ROS_WARN(
          "drum_synth: the trial that ended at %.6f s was reported after its audio went on; the next trial's "
          "audio will not start afresh",
          msg->end.toSec());
  }

  void onHits(const drum_msgs::DrumHits::ConstPtr& msg)
  {
    const std::uint64_t start_ns = msg->window_start.toNSec(), end_ns = msg->window_end.toNSec();
    const std::uint32_t rate = synth_->sampleRate();
    if (end_ns < start_ns)
    {
      ROS_ERROR("drum_synth: a /drum/hits window ends (%.9f s) before it starts (%.9f s); ignored",
                msg->window_end.toSec(), msg->window_start.toSec());
      return;
    }
    const std::uint64_t s0 = drum_audio::sampleAtNanos(start_ns, rate), s1 = drum_audio::sampleAtNanos(end_ns, rate);
    if (!started_ || (next_trial_sample_ && s0 == *next_trial_sample_))
    {
      synth_->startTrial(s0);
      started_ = true;
      next_trial_sample_.reset();
    }
    else if (start_ns > last_end_ns_)
    {
      ROS_ERROR(
          "drum_synth: GAP in /drum/hits: this window starts at %.9f s but the previous one ended at "
          "%.9f s; %.6f s of audio are filled with the synth's own output (hits in the gap are lost)",
          msg->window_start.toSec(), last_end_ns_ * 1e-9, (start_ns - last_end_ns_) * 1e-9);
      if (s0 > synth_->position())
        publish(synth_->position(), s0 - synth_->position());
    }
    else if (start_ns < last_end_ns_)
    {
      ROS_ERROR(
          "drum_synth: /drum/hits went BACK in time: this window starts at %.9f s but the previous one "
          "ended at %.9f s; the audio stream restarts at sample %llu",
          msg->window_start.toSec(), last_end_ns_ * 1e-9, static_cast<unsigned long long>(s0));
      synth_->reset(s0);
    }
    last_end_ns_ = end_ns;

    for (const auto& h : msg->hits)
    {
      const std::size_t drum = synth_->drumIndex(h.drum);
      if (drum == drum_audio::DrumSynth::kNoDrum)
      {
        if (unknown_drum_.shouldLog())
          ROS_WARN("drum_synth: a hit on '%s', which the kit does not have, is ignored (%lu so far)", h.drum.c_str(),
                   unknown_drum_.count());
        continue;
      }
      const std::uint64_t stamp_ns = h.stamp.toNSec();
      if ((stamp_ns < start_ns || stamp_ns >= end_ns) && outside_.shouldLog())
        ROS_WARN("drum_synth: a hit at %.9f s lies outside its window [%.9f, %.9f) (%lu so far)", h.stamp.toSec(),
                 msg->window_start.toSec(), msg->window_end.toSec(), outside_.count());
      drum_audio::Hit hit;
      hit.sample = drum_audio::sampleAtNanos(stamp_ns, rate);
      hit.drum = drum;
      hit.speed = h.speed;
      hit.radius = synth_->radiusFraction(drum, h.position.x, h.position.y);
      // A hit whose sample was already published is played as soon as possible rather than lost.
      if (hit.sample < synth_->position())
        hit.sample = synth_->position();
      if (!synth_->addHit(hit) && invalid_.shouldLog())
        ROS_WARN("drum_synth: a hit on %s with speed %g is invalid and ignored (%lu so far)", h.drum.c_str(), h.speed,
                 invalid_.count());
    }
    publish(s0, s1 - s0);
  }

  ros::NodeHandle nh_, pnh_;
  std::unique_ptr<drum_audio::DrumSynth> synth_;
  ros::Publisher pub_;
  ros::Subscriber sub_, done_sub_;
  std::vector<std::string> wait_for_nodes_;
  ros::WallTimer connection_check_;
  std::optional<std::uint64_t> next_trial_sample_;  // where the next trial's audio starts afresh
  bool started_ = false;
  std::uint64_t last_end_ns_ = 0;
  Occurrences unknown_drum_, outside_, invalid_;
};

SynthNode::SynthNode(const ros::NodeHandle& node, const ros::NodeHandle& private_node)
  : impl_(std::make_unique<Impl>(node, private_node))
{
}

SynthNode::~SynthNode() = default;

}  // namespace drum_audio
