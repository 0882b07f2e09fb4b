#include "drum_audio/synth_nodelet.h"

#include <pluginlib/class_list_macros.hpp>

PLUGINLIB_EXPORT_CLASS(drum_audio::SynthNodelet, nodelet::Nodelet)
