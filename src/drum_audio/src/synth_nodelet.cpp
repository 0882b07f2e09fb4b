// drum_audio/SynthNodelet: the synth as a nodelet, the same SynthNode as the stand-alone drum_synth. Its callbacks
// run on the nodelet's single-threaded queue; the simulator's hits arrive as shared pointers.
#include "drum_audio/synth_node.h"

#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <memory>

namespace drum_audio
{

class SynthNodelet : public nodelet::Nodelet
{
  void onInit() override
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

  std::unique_ptr<SynthNode> node_;
};

}  // namespace drum_audio

PLUGINLIB_EXPORT_CLASS(drum_audio::SynthNodelet, nodelet::Nodelet)
