// SynthNode: the ROS glue of the synth, the one class behind both the stand-alone node (drum_synth) and the
// nodelet (drum_audio/SynthNodelet). It renders each /drum/hits window into the /drum/audio chunk of exactly
// its span of sim time (src/synth_node.cpp says how it treats windows that do not tile); its callbacks must
// run one at a time (a node's spin, a nodelet's single-threaded queue).
#pragma once

#include <ros/node_handle.h>

#include <memory>

namespace drum_audio
{

class SynthNode
{
public:
  // `node` resolves the topics and kit_description, `private_node` the synth's parameters (config/synth.yaml).
  // Throws SynthError naming what is wrong with them.
  SynthNode(const ros::NodeHandle& node, const ros::NodeHandle& private_node);
  ~SynthNode();

private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace drum_audio
