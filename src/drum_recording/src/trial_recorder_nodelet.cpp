#include "drum_recording/trial_recorder_nodelet.h"

#include "drum_recording/trial_recorder.h"

#include <pluginlib/class_list_macros.hpp>

namespace drum_recording
{

TrialRecorderNodelet::TrialRecorderNodelet() = default;
TrialRecorderNodelet::~TrialRecorderNodelet() = default;

void TrialRecorderNodelet::onInit()
{
  try
  {
    node_ = std::make_unique<TrialRecorder>(getNodeHandle(), getPrivateNodeHandle());
  }
  catch (const std::exception& e)
  {
    NODELET_FATAL("%s", e.what());
    throw;
  }
}

}  // namespace drum_recording

PLUGINLIB_EXPORT_CLASS(drum_recording::TrialRecorderNodelet, nodelet::Nodelet)
