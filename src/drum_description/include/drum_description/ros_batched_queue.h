// A callback queue served in batches by a thread of its own, for the nodes (nodelets) that take a message for every
// few simulated milliseconds (the recorder, the synth). Header-only, as ros_parameters.h: include it from nodes only
// (they link roscpp).
#pragma once

#include <ros/callback_queue.h>

#include <pthread.h>

#include <atomic>
#include <chrono>
#include <string>
#include <thread>

namespace drum_description
{

// Its thread takes whatever is queued, then sleeps a millisecond: woken for each message, as the queue's own wait (or a
// nodelet manager's threads) would, it cost the simulator's process a context switch or two per message, thirty
// thousand a second. Set it on a NodeHandle (setCallbackQueue) before subscribing, and declare it before what its
// callbacks use; stop() it before that goes (its destructor stops it too).
class BatchedQueue
{
public:
  explicit BatchedQueue(const std::string& thread_name)
    : thread_([this, thread_name] {
      pthread_setname_np(pthread_self(), thread_name.substr(0, 15).c_str());  // what a per-thread cost table calls it
      while (running_)
      {
        queue_.callAvailable();
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
    })
  {
  }
  ~BatchedQueue() { stop(); }
  BatchedQueue(const BatchedQueue&) = delete;
  BatchedQueue& operator=(const BatchedQueue&) = delete;

  ros::CallbackQueue* queue() { return &queue_; }
  bool isEmpty() { return queue_.isEmpty(); }
  // Waits for the batch in hand; no callback runs after it.
  void stop()
  {
    running_ = false;
    if (thread_.joinable())
      thread_.join();
  }

private:
  ros::CallbackQueue queue_;
  std::atomic<bool> running_{ true };
  std::thread thread_;  // last: it starts once the rest is built
};

}  // namespace drum_description
