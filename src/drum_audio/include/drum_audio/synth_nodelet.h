// drum_audio/SynthNodelet: the synth as a nodelet, the same SynthNode as the stand-alone drum_synth. Its callbacks
// run on the nodelet's single-threaded queue; the simulator's hits arrive as shared pointers. Loaded by name through
// pluginlib (nodelet_plugins.xml), or made directly by a program that composes the nodelets it links
// (trial_pipeline).
#pragma once

#include <nodelet/nodelet.h>

#include <memory>

namespace drum_audio
{

class SynthNode;

class SynthNodelet : public nodelet::Nodelet
{
public:
  SynthNodelet();  // out of line, as the destructor: the node's class is complete only there
  ~SynthNodelet() override;

private:
  void onInit() override;

  std::unique_ptr<SynthNode> node_;
};

}  // namespace drum_audio
