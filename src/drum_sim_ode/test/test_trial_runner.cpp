// The trial protocol and the publishing schedule, with a recorder in place of ROS.
#include "drum_sim_ode/demo_trajectory.h"
#include "drum_sim_ode/trial_runner.h"

#include "fixtures.h"

#include <gtest/gtest.h>

#include <algorithm>

using namespace drum_sim_ode;
using drum_sim_ode_test::description;

namespace
{

struct Recorder : RunnerOutputs
{
  std::vector<int64_t> clock, joint_states, tf, camera;
  std::vector<HitsWindow> windows;
  std::vector<TrialReport> done;
  std::vector<std::vector<double>> positions;

  void publishClock(int64_t t) override { clock.push_back(t); }
  void publishJointState(int64_t t, const Simulation& sim) override
  {
    joint_states.push_back(t);
    positions.push_back(sim.positions());
  }
  void publishTf(int64_t t, const Simulation&) override { tf.push_back(t); }
  void publishCamera(int64_t t, const Simulation&) override { camera.push_back(t); }
  void publishHits(const HitsWindow& w) override { windows.push_back(w); }
  void publishTrialDone(const TrialReport& r) override { done.push_back(r); }
};

RunnerParams params()
{
  RunnerParams p;
  p.tail_ns = 200000000;
  return p;
}

JointTrajectory stroke(double at)
{
  return makeDemoTrajectory(description().urdf, description().kit, description().ready, { { at, "SD" } });
}

void runTrial(TrialRunner& runner)
{
  runner.start();
  while (!runner.step())
    ASSERT_EQ(runner.state(), TrialRunner::State::Running);
}

void expectEvenlySpaced(const std::vector<int64_t>& stamps, int64_t period, const std::string& what)
{
  ASSERT_FALSE(stamps.empty()) << what;
  EXPECT_EQ(stamps.front(), 0) << what;
  for (std::size_t k = 1; k < stamps.size(); ++k)
    ASSERT_EQ(stamps[k] - stamps[k - 1], period) << what << " #" << k;
}

}  // namespace

TEST(TrialRunner, PausedUntilATrajectoryIsAcceptedAndStarted)
{
  Simulation sim(description().urdf, description().kit, description().ready, {});
  Recorder out;
  TrialRunner runner(sim, params(), out);
  EXPECT_EQ(runner.state(), TrialRunner::State::Paused);
  EXPECT_FALSE(runner.step());  // nothing happens while paused
  EXPECT_EQ(runner.now(), 0);
  EXPECT_EQ(runner.submit(stroke(1.5), 0), "");
  EXPECT_EQ(runner.state(), TrialRunner::State::Ready);
  EXPECT_TRUE(out.joint_states.empty());
  runner.start();
  EXPECT_EQ(out.clock, std::vector<int64_t>{ 0 });
  EXPECT_EQ(out.joint_states, std::vector<int64_t>{ 0 });
}

// Two trials run once for the suite: a stroke at once, then another 0.3 s after the pause by an absolute stamp.
class TwoTrials : public ::testing::Test
{
protected:
  struct Run
  {
    RunnerParams params = ::params();
    Recorder out;
    int64_t first_planned_end = 0, second_start = 0;
    TrialRunner::State state_after_first = TrialRunner::State::Running;
    int64_t now_after_first = 0;
    std::vector<double> positions_after_first, ready;
  };

  static void SetUpTestSuite()
  {
    run_ = new Run;
    Simulation sim(description().urdf, description().kit, description().ready, {});
    TrialRunner runner(sim, run_->params, run_->out);
    ASSERT_EQ(runner.submit(stroke(1.5), 0), "");
    run_->first_planned_end = runner.trialEndNs();
    runTrial(runner);
    run_->state_after_first = runner.state();
    run_->now_after_first = runner.now();
    run_->positions_after_first = sim.positions();
    run_->ready = sim.readyPose();
    run_->second_start = runner.now() + 300000000;
    ASSERT_EQ(runner.submit(stroke(1.5), run_->second_start), "");
    runTrial(runner);
  }
  static void TearDownTestSuite()
  {
    delete run_;
    run_ = nullptr;
  }
  void SetUp() override { ASSERT_EQ(run_->out.done.size(), 2u) << "the two trials did not both report"; }

  static const Run& run() { return *run_; }
  static const TrialReport& first() { return run_->out.done[0]; }
  static const TrialReport& second() { return run_->out.done[1]; }

private:
  static Run* run_;
};
TwoTrials::Run* TwoTrials::run_ = nullptr;

TEST_F(TwoTrials, TheFirstReportsItsSpanAndItsHit)
{
  EXPECT_TRUE(first().ok);
  EXPECT_EQ(first().trial, 0u);
  EXPECT_EQ(first().start_ns, 0);
  EXPECT_EQ(first().end_ns, run().first_planned_end);
  EXPECT_EQ(first().hits, 1u);
}

TEST_F(TwoTrials, ATrialEndsOnTheStreamsCommonGridAfterItsTail)
{
  const RunnerParams& p = run().params;
  EXPECT_EQ(streamPhasePeriod(p), 20000000);  // lcm of 5 ms states/clock, 10 ms windows, 20 ms frames/tf
  EXPECT_EQ(first().end_ns % streamPhasePeriod(p), 0);
  EXPECT_GE(first().end_ns, stroke(1.5).points.back().time_from_start_ns + p.tail_ns);
  EXPECT_LT(first().end_ns, stroke(1.5).points.back().time_from_start_ns + p.tail_ns + streamPhasePeriod(p));
}

TEST_F(TwoTrials, AfterATrialItPausesWhereItEndedInTheReadyPose)
{
  EXPECT_EQ(run().state_after_first, TrialRunner::State::Paused);
  EXPECT_EQ(run().now_after_first, first().end_ns);
  for (std::size_t j = 0; j < run().ready.size(); ++j)
    EXPECT_NEAR(run().positions_after_first[j], run().ready[j], 1e-12);
}

TEST_F(TwoTrials, TheSecondStartsAtItsAbsoluteStamp)
{
  EXPECT_EQ(second().trial, 1u);
  EXPECT_EQ(second().start_ns, run().second_start);
  EXPECT_EQ(second().hits, 1u);
}

TEST_F(TwoTrials, EveryStreamRunsOnWithoutGapOrRepeat)
{
  const RunnerParams& p = run().params;
  expectEvenlySpaced(run().out.joint_states, p.joint_state_period_ns, "joint states");
  expectEvenlySpaced(run().out.tf, p.tf_period_ns, "tf");
  expectEvenlySpaced(run().out.camera, p.camera_period_ns, "camera");
  // The clock says the time once more as the second trial starts: that trial's recording begins with it.
  std::vector<int64_t> clock = run().out.clock;
  const auto again = std::adjacent_find(clock.begin(), clock.end());
  ASSERT_NE(again, clock.end()) << "no /clock as the second trial starts";
  EXPECT_EQ(*again, first().end_ns);
  clock.erase(again);
  expectEvenlySpaced(clock, p.clock_period_ns, "clock");
  EXPECT_EQ(run().out.joint_states.back(), second().end_ns);
}

TEST_F(TwoTrials, HitsWindowsTileTimeWithEveryHitInside)
{
  int64_t expected_start = 0;
  int hits = 0;
  for (const HitsWindow& w : run().out.windows)
  {
    ASSERT_EQ(w.start_ns, expected_start);
    ASSERT_EQ(w.end_ns - w.start_ns, run().params.hits_window_ns);
    for (const DrumHit& h : w.hits)
    {
      EXPECT_GE(h.stamp_ns, w.start_ns);
      EXPECT_LT(h.stamp_ns, w.end_ns);
      ++hits;
    }
    expected_start = w.end_ns;
  }
  EXPECT_EQ(expected_start, second().end_ns);
  EXPECT_EQ(hits, 2);
}

TEST_F(TwoTrials, TheFirstStateAfterThePauseIsTheReadyPose)
{
  const std::size_t after = (first().end_ns / run().params.joint_state_period_ns) + 1;
  ASSERT_LT(after, run().out.positions.size());
  EXPECT_NEAR(run().out.positions[after][0], run().ready[0], 1e-9);
}

TEST(TrialRunner, ATrialStartedWhereTheLastEndedRepeatsItRelativeToItsStart)
{
  Simulation sim(description().urdf, description().kit, description().ready, {});
  Recorder out;
  TrialRunner runner(sim, params(), out);
  for (int trial = 0; trial < 2; ++trial)
  {
    ASSERT_EQ(runner.submit(stroke(1.5), 0), "");
    runTrial(runner);
  }
  const int64_t start1 = out.done[1].start_ns;
  ASSERT_EQ(start1, out.done[0].end_ns);
  const auto first = std::find(out.joint_states.begin(), out.joint_states.end(), start1) - out.joint_states.begin();
  ASSERT_EQ(static_cast<std::size_t>(first) * 2, out.joint_states.size() - 1);  // two trials of the same length
  for (std::size_t k = 0; k < static_cast<std::size_t>(first); ++k)
  {
    ASSERT_EQ(out.joint_states[first + 1 + k] - start1, out.joint_states[k + 1]);
    ASSERT_EQ(out.positions[first + 1 + k], out.positions[k + 1]) << "state " << k + 1;
  }
  std::vector<int64_t> onsets;
  for (const HitsWindow& w : out.windows)
    for (const DrumHit& h : w.hits)
      onsets.push_back(h.stamp_ns);
  ASSERT_EQ(onsets.size(), 2u);
  EXPECT_EQ(onsets[1] - start1, onsets[0]);
}

TEST(TrialRunner, IdenticalRunsPublishIdenticalData)
{
  std::vector<Recorder> runs(2);
  for (Recorder& out : runs)
  {
    Simulation sim(description().urdf, description().kit, description().ready, {});
    TrialRunner runner(sim, params(), out);
    ASSERT_EQ(runner.submit(makeDemoTrajectory(description().urdf, description().kit, description().ready,
                                               { { 1.5, "SD" }, { 1.6, "HH" } }),
                            0),
              "");
    runTrial(runner);
  }
  EXPECT_EQ(runs[0].joint_states, runs[1].joint_states);
  EXPECT_EQ(runs[0].positions, runs[1].positions);  // exact: operator== on doubles
  ASSERT_EQ(runs[0].windows.size(), runs[1].windows.size());
  std::size_t hits = 0;
  for (std::size_t k = 0; k < runs[0].windows.size(); ++k)
  {
    ASSERT_EQ(runs[0].windows[k].hits.size(), runs[1].windows[k].hits.size());
    for (std::size_t h = 0; h < runs[0].windows[k].hits.size(); ++h, ++hits)
    {
      EXPECT_EQ(runs[0].windows[k].hits[h].stamp_ns, runs[1].windows[k].hits[h].stamp_ns);
      EXPECT_EQ(runs[0].windows[k].hits[h].speed, runs[1].windows[k].hits[h].speed);
    }
  }
  EXPECT_EQ(hits, 2u);
}

TEST(TrialRunner, BadTrajectoriesAreRefusedAndSaySo)
{
  Simulation sim(description().urdf, description().kit, description().ready, {});
  Recorder out;
  TrialRunner runner(sim, params(), out);
  JointTrajectory unknown{ { "elbow" }, { TrajectoryPoint{ 100000000, { 0.1 }, {}, {} } } };
  EXPECT_NE(runner.submit(unknown, 0).find("unknown joint 'elbow'"), std::string::npos);
  ASSERT_EQ(out.done.size(), 1u);
  EXPECT_FALSE(out.done[0].ok);
  EXPECT_NE(out.done[0].message.find("rejected"), std::string::npos);
  EXPECT_EQ(runner.state(), TrialRunner::State::Paused);

  ASSERT_EQ(runner.submit(stroke(1.5), 0), "");
  EXPECT_NE(runner.submit(stroke(1.5), 0).find("already waiting"), std::string::npos);
  runner.start();
  for (int i = 0; i < 100; ++i)
    runner.step();
  EXPECT_NE(runner.submit(stroke(1.5), 0).find("running"), std::string::npos);
  while (!runner.step())
  {
  }
  // A start in the past.
  EXPECT_NE(runner.submit(stroke(1.5), runner.now() - 1000000).find("past"), std::string::npos);
  EXPECT_EQ(out.done.back().trial, 1u);  // the index the refused trial would have had
}

TEST(TrialRunner, PeriodsMustBeWholeStepsAndNamed)
{
  RunnerParams p;
  p.camera_period_ns = 33333333;  // 30 Hz is not a whole number of 1 ms steps
  try
  {
    validateRunnerParams(p, 1000000);
    FAIL();
  }
  catch (const ModelError& e)
  {
    EXPECT_NE(std::string(e.what()).find("camera/rate"), std::string::npos) << e.what();
  }
  p = RunnerParams{};
  p.hits_window_ns = 0;
  EXPECT_THROW(validateRunnerParams(p, 1000000), ModelError);
  p = RunnerParams{};
  p.hits_window_ns = 2500000;
  EXPECT_THROW(validateRunnerParams(p, 1000000), ModelError);
  p.hits_window_ns = 2500000;
  EXPECT_NO_THROW(validateRunnerParams(p, 500000));
}
