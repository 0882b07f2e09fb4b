#include "drum_sim_ode/trial_runner.h"

#include <algorithm>
#include <numeric>
#include <sstream>

namespace drum_sim_ode
{

void validateRunnerParams(const RunnerParams& p, int64_t step_ns)
{
  auto period = [&](int64_t value, const std::string& name, bool may_be_off, const std::string& unit) {
    if (value == 0 && may_be_off)
      return;
    if (value <= 0 || value % step_ns != 0)
    {
      std::ostringstream out;
      out << name << ": its period (" << value * 1e-9 << " s) must be a whole number of physics steps ("
          << step_ns * 1e-9 << " s)" << unit;
      throw ModelError(out.str());
    }
  };
  period(p.clock_period_ns, "clock_rate", true, "; 0 turns it off");
  period(p.joint_state_period_ns, "joint_state_rate", true, "; 0 turns it off");
  period(p.tf_period_ns, "tf_rate", true, "; 0 turns it off");
  period(p.camera_period_ns, "camera/rate", true, "; 0 turns it off");
  period(p.hits_window_ns, "hits_window", false, "");
  if (p.tail_ns < 0)
    throw ModelError("tail must not be negative");
}

int64_t streamPhasePeriod(const RunnerParams& p)
{
  int64_t lcm = p.hits_window_ns;
  for (int64_t period : { p.clock_period_ns, p.joint_state_period_ns, p.tf_period_ns, p.camera_period_ns })
    if (period > 0)
      lcm = std::lcm(lcm, period);
  return lcm;
}

TrialRunner::TrialRunner(Simulation& sim, const RunnerParams& params, RunnerOutputs& outputs)
  : sim_(sim)
  , params_(params)
  , outputs_(outputs)
{
  validateRunnerParams(params_, sim_.params().step_ns);
  alignment_ns_ = streamPhasePeriod(params_);
}

std::string TrialRunner::submit(const JointTrajectory& trajectory, int64_t stamp_ns)
{
  std::string reason;
  if (state_ != State::Paused)
    reason = state_ == State::Ready ? "a trajectory is already waiting to run" : "a trial is running";
  else
  {
    try
    {
      sim_.setTrajectory(trajectory, stamp_ns == 0 ? sim_.timeNs() : stamp_ns);
    }
    catch (const TrajectoryError& e)
    {
      reason = e.what();
    }
  }
  if (!reason.empty())
  {
    TrialReport report;
    report.trial = trials_;
    report.start_ns = report.end_ns = sim_.timeNs();
    report.ok = false;
    report.message = "trajectory rejected: " + reason;
    outputs_.publishTrialDone(report);
    return reason;
  }
  state_ = State::Ready;
  const int64_t wanted = std::max(sim_.trajectoryEndNs() + params_.tail_ns, sim_.timeNs() + sim_.params().step_ns);
  end_ns_ = (wanted + alignment_ns_ - 1) / alignment_ns_ * alignment_ns_;
  return "";
}

void TrialRunner::start()
{
  if (state_ != State::Ready)
    return;
  state_ = State::Running;
  trial_hits_ = 0;
  if (published_until_ns_ < sim_.timeNs())
    publishDue(sim_.timeNs());
  else  // the streams of this instant went out as the last trial ended; its time, again, starts this one's recording
    outputs_.publishClock(sim_.timeNs());
}

bool TrialRunner::step()
{
  if (state_ != State::Running)
    return false;
  sim_.step();
  const std::vector<DrumHit>& hits = sim_.hits();
  for (; hits_taken_ < hits.size(); ++hits_taken_)
  {
    pending_.push_back(hits[hits_taken_]);
    ++trial_hits_;
  }
  const int64_t t = sim_.timeNs();
  publishDue(t);
  if (t < end_ns_)
    return false;

  TrialReport report;
  report.trial = trials_++;
  report.start_ns = sim_.trajectoryStartNs();
  report.end_ns = t;
  report.hits = trial_hits_;
  if (!due(t, params_.clock_period_ns))
    outputs_.publishClock(t);  // the time it pauses at, whatever the clock rate
  outputs_.publishTrialDone(report);
  sim_.reset();
  hits_taken_ = 0;
  state_ = State::Paused;
  return true;
}

void TrialRunner::publishDue(int64_t t)
{
  published_until_ns_ = t;
  if (t == 0 || due(t, params_.clock_period_ns))
    outputs_.publishClock(t);
  if (due(t, params_.joint_state_period_ns))
    outputs_.publishJointState(t, sim_);
  if (due(t, params_.tf_period_ns))
    outputs_.publishTf(t, sim_);
  if (due(t, params_.camera_period_ns))
    outputs_.publishCamera(t, sim_);
  if (t > 0 && due(t, params_.hits_window_ns))
  {
    HitsWindow window;
    window.start_ns = t - params_.hits_window_ns;
    window.end_ns = t;
    auto later =
        std::stable_partition(pending_.begin(), pending_.end(), [&](const DrumHit& h) { return h.stamp_ns < t; });
    window.hits.assign(pending_.begin(), later);
    pending_.erase(pending_.begin(), later);
    std::stable_sort(window.hits.begin(), window.hits.end(),
                     [](const DrumHit& a, const DrumHit& b) { return a.stamp_ns < b.stamp_ns; });
    outputs_.publishHits(window);
  }
}

}  // namespace drum_sim_ode
