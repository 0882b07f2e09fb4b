// drum_recording/TrialRecorderNodelet: the recorder as a nodelet, the same TrialRecorder as the stand-alone
// trial_recorder (on threads of its own). From the nodelets of its manager it takes every message serialised once,
// straight into the bag.
#include "drum_recording/trial_recorder.h"

#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <memory>

namespace drum_recording
{

class TrialRecorderNodelet : public nodelet::Nodelet
{
  void onInit() override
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

  std::unique_ptr<TrialRecorder> node_;
};

}  // namespace drum_recording

PLUGINLIB_EXPORT_CLASS(drum_recording::TrialRecorderNodelet, nodelet::Nodelet)
