// drum_audio/SynthNodelet: the synth as a nodelet, the same SynthNode as the stand-alone drum_synth. Its callbacks
// run on a queue and thread of its own; the simulator's hits arrive as shared pointers. Loaded by name through
// pluginlib (nodelet_plugins.xml), or made directly by a program that composes the nodelets it links
// (trial_pipeline).
#pragma once

#include "drum_audio/synth_node.h"

#include <drum_description/ros_batched_queue.h>
#include <drum_description/ros_nodelet.h>

namespace drum_audio
{

class SynthNodelet : public drum_description::NodeNodelet<SynthNode>
{
public:
  ~SynthNodelet() override
  {
    queue_.stop();
    releaseNode();  // before the queue its subscriptions are on
  }

private:
  ros::NodeHandle nodeHandle() override { return onQueue(getNodeHandle()); }
  ros::NodeHandle privateHandle() override { return onQueue(getPrivateNodeHandle()); }
  ros::NodeHandle onQueue(ros::NodeHandle handle)
  {
    handle.setCallbackQueue(queue_.queue());
    return handle;
  }

  // Its callbacks taken in batches: on the manager's queue, each of the simulator's hits windows (one per 10 ms of sim
  // time) woke two of the manager's threads, 640 context switches a trial.
  drum_description::BatchedQueue queue_{ "drum_synth" };
};

}  // namespace drum_audio
