// The trial protocol and the publishing schedule, without ROS (the node implements RunnerOutputs with
// publishers; tests implement it with vectors).
//
// Time starts at 0, paused. A trajectory is accepted only while paused; its start is an absolute sim time
// (0: now) that must not be in the past. start() lets time run: the robot holds until the start, follows the
// trajectory, holds the last point for the tail, and at the end (rounded up to streamPhasePeriod(), so that
// every window of the trial is out and the next trial starts in phase with every stream) the trial is reported done,
// the world is reset to the ready pose and time pauses again, never going back. Everything is published at multiples of
// its period from sim time 0, and a sim time's messages are published once, when time first reaches it, so consecutive
// trials continue every stream without a gap or a repeat. Hits windows [k W, (k + 1) W) go out when time reaches (k +
// 1) W.
#pragma once

#include "drum_sim_ode/simulation.h"

#include <cstdint>
#include <string>
#include <vector>

namespace drum_sim_ode
{

struct RunnerParams
{
  int64_t clock_period_ns = 5000000;        // /clock while running (0: only at the start and end of a trial)
  int64_t joint_state_period_ns = 5000000;  // /joint_states (0: off)
  int64_t tf_period_ns = 20000000;          // /tf of the moving links (0: off)
  int64_t camera_period_ns = 20000000;      // head camera (0: off)
  int64_t hits_window_ns = 10000000;        // /drum/hits windows (must be > 0)
  int64_t tail_ns = 500000000;              // held after the trajectory's last point
};

// Throws ModelError naming the parameter (as in config/sim.yaml) when a period is not a whole, positive
// number of physics steps or the tail is negative.
void validateRunnerParams(const RunnerParams& params, int64_t step_ns);

// The least common multiple of every stream's period. Trials end (and the next one starts) on a multiple
// of it, so every trial sees every stream in the same phase: the same trajectory and seed give the same
// data relative to the trial's start, whichever trials came before it on the same simulator.
int64_t streamPhasePeriod(const RunnerParams& params);

struct HitsWindow
{
  int64_t start_ns = 0;
  int64_t end_ns = 0;
  std::vector<DrumHit> hits;  // start_ns <= stamp < end_ns, in time order
};

struct TrialReport
{
  uint32_t trial = 0;    // counts trials from 0
  int64_t start_ns = 0;  // sim time of the trajectory's time_from_start 0
  int64_t end_ns = 0;    // sim time the trial ended and time paused
  uint32_t hits = 0;     // strikes found while the trial ran
  bool ok = true;        // false: the trajectory was rejected (message says why)
  std::string message;
};

class RunnerOutputs
{
public:
  virtual ~RunnerOutputs() = default;
  virtual void publishClock(int64_t t_ns) = 0;
  virtual void publishJointState(int64_t t_ns, const Simulation& sim) = 0;
  virtual void publishTf(int64_t t_ns, const Simulation& sim) = 0;
  virtual void publishCamera(int64_t t_ns, const Simulation& sim) = 0;
  virtual void publishHits(const HitsWindow& window) = 0;
  virtual void publishTrialDone(const TrialReport& report) = 0;
};

class TrialRunner
{
public:
  enum class State
  {
    Paused,   // no trajectory: time stands still
    Ready,    // a trajectory is accepted; start() lets time run
    Running,  // time runs until the trial ends
  };

  TrialRunner(Simulation& sim, const RunnerParams& params, RunnerOutputs& outputs);

  State state() const { return state_; }
  int64_t now() const { return sim_.timeNs(); }
  uint32_t trialsStarted() const { return trials_; }
  int64_t trialEndNs() const { return end_ns_; }

  // Offers a trajectory to start at stamp_ns (0: now). Returns "" when accepted; otherwise the reason, which
  // is also reported as a TrialDone with ok = false.
  std::string submit(const JointTrajectory& trajectory, int64_t stamp_ns);
  // Ready -> Running.
  void start();
  // While Running: one physics step and what falls due at its end. Returns true when that ended the trial
  // (reported, world reset, Paused again).
  bool step();

private:
  void publishDue(int64_t t_ns);
  static bool due(int64_t t_ns, int64_t period_ns) { return period_ns > 0 && t_ns % period_ns == 0; }

  Simulation& sim_;
  RunnerParams params_;
  RunnerOutputs& outputs_;
  State state_ = State::Paused;
  uint32_t trials_ = 0;
  int64_t end_ns_ = 0;
  int64_t alignment_ns_ = 0;         // streamPhasePeriod(params_)
  int64_t published_until_ns_ = -1;  // latest sim time whose messages are out
  std::size_t hits_taken_ = 0;       // of sim_.hits()
  std::vector<DrumHit> pending_;     // found, not yet in a published window
  uint32_t trial_hits_ = 0;
};

}  // namespace drum_sim_ode
