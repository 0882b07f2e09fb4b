// TrialRecorder: the ROS glue of the long-lived trial recorder, the one class behind both the stand-alone node
// (trial_recorder) and the nodelet (drum_recording/TrialRecorderNodelet). It subscribes once to every topic of
// ~topics (any type, ~latched_topics re-written at the start of each bag) and serves ~start (open a bag) and
// ~stop (close it once the sim-time streams cover the trial's end). Its callbacks run on a queue and two threads of
// its own, because ~stop waits while messages keep arriving.
#pragma once

#include <drum_msgs/StartRecording.h>
#include <drum_msgs/StopRecording.h>
#include <ros/node_handle.h>

#include <memory>
#include <string>

namespace drum_recording
{

class TrialRecorder
{
public:
  // Throws std::invalid_argument when ~topics is missing.
  TrialRecorder(const ros::NodeHandle& node, const ros::NodeHandle& private_node);
  ~TrialRecorder();

  // What ~start and ~stop answer; a program that holds the recorder (trial_pipeline) calls them directly, from any
  // thread.
  drum_msgs::StartRecording::Response start(const std::string& path);
  drum_msgs::StopRecording::Response stop(const ros::Time& until, double timeout_s);

private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace drum_recording
