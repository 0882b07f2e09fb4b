// trial_recorder: the recorder as a stand-alone node (the nodelet drum_recording/TrialRecorderNodelet is the same
// TrialRecorder). Used by the dataset workers; scripts/record.sh and record.launch record with their own.
#include "drum_recording/trial_recorder.h"

#include <ros/ros.h>

#include <memory>

int main(int argc, char** argv)
{
  ros::init(argc, argv, "trial_recorder");
  std::unique_ptr<drum_recording::TrialRecorder> node;
  try
  {
    node = std::make_unique<drum_recording::TrialRecorder>(ros::NodeHandle(), ros::NodeHandle("~"));
  }
  catch (const std::exception& e)
  {
    ROS_FATAL("trial_recorder: %s", e.what());
    return 1;
  }
  ros::waitForShutdown();  // the recorder spins threads of its own
  return 0;
}
