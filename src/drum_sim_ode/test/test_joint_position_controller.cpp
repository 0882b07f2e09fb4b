// Joint position mode: holding the ready pose, tracking a smooth reference, and the effort limits.
#include "drum_sim_ode/simulation.h"

#include "fixtures.h"

#include <drum_description/stick_chain.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

using namespace drum_sim_ode;
using drum_sim_ode_test::description;

namespace
{

// Every joint swings A sin(2 pi t / T) about the ready pose, ramped in over the first period so that it starts
// at rest, given at points 50 ms apart with exact velocities and accelerations (quintic interpolation).
JointTrajectory swing(const Simulation& sim, double amplitude, double period, double duration)
{
  JointTrajectory t;
  t.joint_names = sim.jointNames();
  const double w = 2 * M_PI / period;
  for (int k = 1; k * 0.05 <= duration + 1e-9; ++k)
  {
    const double s = k * 0.05;
    const double sn = std::sin(w * s), cs = std::cos(w * s);
    double q, v, a;
    if (s < period)
    {
      q = s / period * amplitude * sn;
      v = amplitude / period * sn + s / period * amplitude * w * cs;
      a = 2 * amplitude * w / period * cs - s / period * amplitude * w * w * sn;
    }
    else
    {
      q = amplitude * sn;
      v = amplitude * w * cs;
      a = -amplitude * w * w * sn;
    }
    TrajectoryPoint p;
    p.time_from_start_ns = std::llround(s * 1e9);
    for (std::size_t j = 0; j < t.joint_names.size(); ++j)
    {
      p.positions.push_back(sim.readyPose()[j] + q);
      p.velocities.push_back(v);
      p.accelerations.push_back(a);
    }
    t.points.push_back(p);
  }
  return t;
}

struct Tracking
{
  double joint_error = 0.0;  // rad, largest over joints and steps
  double tip_error = 0.0;    // m, largest over both tips
  double tip_lag = 0.0;      // s, the delay that best aligns the tips with their reference
};

Tracking track(bool fast_path)
{
  SimulationParams params;
  params.fast_path = fast_path;
  Simulation sim(description().urdf, description().kit, description().ready, params);
  sim.setTrajectory(swing(sim, 0.15, 1.0, 2.25), 0);  // ends at a crest, at rest
  const drum_description::StickChain chain(description().urdf, "right");
  std::vector<int> index;
  for (const std::string& name : chain.jointNames())
    index.push_back(std::find(sim.jointNames().begin(), sim.jointNames().end(), name) - sim.jointNames().begin());
  std::vector<KDL::Vector> actual, reference;
  Tracking out;
  while (sim.timeNs() < sim.trajectoryEndNs())
  {
    sim.step();
    for (std::size_t j = 0; j < sim.jointNames().size(); ++j)
      out.joint_error = std::max(out.joint_error, std::abs(sim.positions()[j] - sim.referencePositions()[j]));
    KDL::JntArray q(chain.size());
    for (unsigned int i = 0; i < chain.size(); ++i)
      q(i) = sim.referencePositions()[index[i]];
    reference.push_back(chain.forward(q).p);
    actual.push_back(sim.linkPose("right_stick_tip").p);
    out.tip_error = std::max(out.tip_error, (actual.back() - reference.back()).Norm());
  }
  // Lag: shift the actual path back by 0 .. 5 steps and keep the shift that fits best.
  double best = 1e9;
  for (int lag = 0; lag <= 5; ++lag)
  {
    double sum = 0.0;
    for (std::size_t k = lag; k < actual.size(); ++k)
      sum += (actual[k] - reference[k - lag]).Norm();
    if (sum < best)
    {
      best = sum;
      out.tip_lag = lag * sim.params().step_ns * 1e-9;
    }
  }
  return out;
}

}  // namespace

TEST(JointPositionController, HoldsTheReadyPose)
{
  for (bool fast : { true, false })
  {
    SimulationParams params;
    params.fast_path = fast;
    Simulation sim(description().urdf, description().kit, description().ready, params);
    for (int i = 0; i < 1000; ++i)
      sim.step();
    for (std::size_t j = 0; j < sim.jointNames().size(); ++j)
    {
      EXPECT_NEAR(sim.positions()[j], sim.readyPose()[j], 1e-8) << sim.jointNames()[j] << " fast path " << fast;
      EXPECT_NEAR(sim.velocities()[j], 0.0, 1e-8);
    }
    EXPECT_LT(sim.efforts()[sim.world().jointIndex("right_s1")], -20.0);  // holding the arm up
  }
}

// The bound the planner can count on: a smooth reference (0.15 rad swings of every joint at 1 Hz) is followed
// to within 1e-6 rad, the stick tip to within 0.05 mm of where the reference puts it and with no lag (on the
// fast path, to rounding; when ODE solves a step its joints drift by some micrometres, which ERP removes).
TEST(JointPositionController, TracksASmoothReferenceTightly)
{
  for (bool fast : { true, false })
  {
    const Tracking t = track(fast);
    std::printf("fast path %d: joint error %.3g rad, tip error %.3g mm, tip lag %.1f ms\n", fast, t.joint_error,
                t.tip_error * 1e3, t.tip_lag * 1e3);
    EXPECT_LT(t.joint_error, 1e-6);
    EXPECT_LT(t.tip_error, fast ? 1e-9 : 5e-5);
    EXPECT_EQ(t.tip_lag, 0.0);
  }
}

TEST(JointPositionController, MotorsStayWithinTheUrdfEffortLimits)
{
  // Ask the right wrist for an impossible jump: it gets there at its torque limit, never beyond.
  Simulation sim(description().urdf, description().kit, description().ready, {});
  const int w1 = sim.world().jointIndex("right_w1");
  JointTrajectory jump{ { "right_w1" }, { TrajectoryPoint{ 1000000, { sim.readyPose()[w1] - 0.5 }, {}, {} } } };
  sim.setTrajectory(jump, 0);
  std::vector<double> gravity(sim.jointNames().size());
  double peak = 0.0;
  for (int i = 0; i < 500; ++i)
  {
    sim.world().gravityTorques(gravity.data());
    sim.step();
    peak = std::max(peak, std::abs(sim.efforts()[w1] + gravity[w1]));  // the motor's part
  }
  EXPECT_LE(peak, 15.0 * 1.01);  // what ODE's hinge feedback measures of a motor at FMax
  EXPECT_GT(peak, 14.0);         // it did saturate
  EXPECT_NEAR(sim.positions()[w1], sim.readyPose()[w1] - 0.5, 1e-3);
}
