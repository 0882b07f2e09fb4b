// drum_recording/TrialRecorderNodelet: the recorder as a nodelet, the same TrialRecorder as the stand-alone
// trial_recorder (on threads of its own). From the nodelets of its manager it takes every message serialised once,
// straight into the bag. Loaded by name through pluginlib (nodelet_plugins.xml), or made directly by a program that
// composes the nodelets it links (trial_pipeline).
#pragma once

#include "drum_recording/trial_recorder.h"

#include <drum_description/ros_nodelet.h>

namespace drum_recording
{

class TrialRecorderNodelet : public drum_description::NodeNodelet<TrialRecorder>
{
};

}  // namespace drum_recording
