#include "drum_audio/synth_nodelet.h"

#include "drum_audio/synth_node.h"

#include <pluginlib/class_list_macros.hpp>

namespace drum_audio
{

SynthNodelet::SynthNodelet() = default;
SynthNodelet::~SynthNodelet() = default;

void SynthNodelet::onInit()
{
  try
  {
    node_ = std::make_unique<SynthNode>(getNodeHandle(), getPrivateNodeHandle());
  }
  catch (const std::exception& e)
  {
    NODELET_FATAL("%s", e.what());
    throw;
  }
}

}  // namespace drum_audio

PLUGINLIB_EXPORT_CLASS(drum_audio::SynthNodelet, nodelet::Nodelet)
