// The trial protocol and the publishing schedule, with a recorder in place of ROS.
#include "drum_sim_ode/demo_trajectory.h"
#include "drum_sim_ode/trial_runner.h"

#include "fixtures.h"

#include <gtest/gtest.h>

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

TEST(TrialRunner, TrialsTileTimeAndEveryStreamRunsOnWithoutGapOrRepeat)
{
  Simulation sim(description().urdf, description().kit, description().ready, {});
  Recorder out;
  const RunnerParams p = params();
  TrialRunner runner(sim, p, out);

  ASSERT_EQ(runner.submit(stroke(1.5), 0), "");
  const int64_t first_end = runner.trialEndNs();
  runTrial(runner);
  ASSERT_EQ(out.done.size(), 1u);
  const TrialReport& one = out.done[0];
  EXPECT_TRUE(one.ok);
  EXPECT_EQ(one.trial, 0u);
  EXPECT_EQ(one.start_ns, 0);
  EXPECT_EQ(one.end_ns, first_end);
  EXPECT_EQ(streamPhasePeriod(p), 20000000);  // lcm of 5 ms states/clock, 10 ms windows, 20 ms frames/tf
  EXPECT_EQ(one.end_ns % streamPhasePeriod(p), 0);
  EXPECT_GE(one.end_ns, stroke(1.5).points.back().time_from_start_ns + p.tail_ns);
  EXPECT_LT(one.end_ns, stroke(1.5).points.back().time_from_start_ns + p.tail_ns + streamPhasePeriod(p));
  EXPECT_EQ(one.hits, 1u);
  EXPECT_EQ(runner.state(), TrialRunner::State::Paused);
  EXPECT_EQ(runner.now(), one.end_ns);  // paused where it ended; the world is back in the ready pose
  for (std::size_t j = 0; j < sim.jointNames().size(); ++j)
    EXPECT_NEAR(sim.positions()[j], sim.readyPose()[j], 1e-12);

  // The second trial starts later than "now" (an absolute stamp) and continues every stream.
  const int64_t start = runner.now() + 300000000;
  ASSERT_EQ(runner.submit(stroke(1.5), start), "");
  runTrial(runner);
  ASSERT_EQ(out.done.size(), 2u);
  EXPECT_EQ(out.done[1].trial, 1u);
  EXPECT_EQ(out.done[1].start_ns, start);
  EXPECT_EQ(out.done[1].hits, 1u);

  expectEvenlySpaced(out.joint_states, p.joint_state_period_ns, "joint states");
  expectEvenlySpaced(out.tf, p.tf_period_ns, "tf");
  expectEvenlySpaced(out.camera, p.camera_period_ns, "camera");
  expectEvenlySpaced(out.clock, p.clock_period_ns, "clock");
  EXPECT_EQ(out.joint_states.back(), out.done[1].end_ns);
  // Hits windows: from 0, back to back, every hit inside its window.
  int64_t expected_start = 0;
  int hits = 0;
  for (const HitsWindow& w : out.windows)
  {
    ASSERT_EQ(w.start_ns, expected_start);
    ASSERT_EQ(w.end_ns - w.start_ns, p.hits_window_ns);
    for (const DrumHit& h : w.hits)
    {
      EXPECT_GE(h.stamp_ns, w.start_ns);
      EXPECT_LT(h.stamp_ns, w.end_ns);
      ++hits;
    }
    expected_start = w.end_ns;
  }
  EXPECT_EQ(expected_start, out.done[1].end_ns);
  EXPECT_EQ(hits, 2);
  // Right after the pause the arm is back at the ready pose; nothing is published twice for one time.
  const std::size_t after = (one.end_ns / p.joint_state_period_ns) + 1;
  EXPECT_NEAR(out.positions[after][0], sim.readyPose()[0], 1e-9);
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
