#include "drum_recording/trial_recorder_nodelet.h"

#include <pluginlib/class_list_macros.hpp>

PLUGINLIB_EXPORT_CLASS(drum_recording::TrialRecorderNodelet, nodelet::Nodelet)
