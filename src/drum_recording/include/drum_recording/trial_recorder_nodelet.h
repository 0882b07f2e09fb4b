// drum_recording/TrialRecorderNodelet: the recorder as a nodelet, the same TrialRecorder as the stand-alone
// trial_recorder (on threads of its own). From the nodelets of its manager it takes every message serialised once,
// straight into the bag. Loaded by name through pluginlib (nodelet_plugins.xml), or made directly by a program that
// composes the nodelets it links (trial_pipeline).
#pragma once

#include <nodelet/nodelet.h>

#include <memory>

namespace drum_recording
{

class TrialRecorder;

class TrialRecorderNodelet : public nodelet::Nodelet
{
public:
  TrialRecorderNodelet();  // out of line, as the destructor: the node's class is complete only there
  ~TrialRecorderNodelet() override;
  // The recorder, once loaded: for a program that holds the nodelet and calls it directly (trial_pipeline).
  TrialRecorder& node() { return *node_; }

private:
  void onInit() override;

  std::unique_ptr<TrialRecorder> node_;
};

}  // namespace drum_recording
