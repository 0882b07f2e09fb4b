// The whole simulation: a stick driven onto a drum, near misses, determinism, the fast path against ODE.
#include "drum_sim_ode/demo_trajectory.h"
#include "drum_sim_ode/simulation.h"

#include "fixtures.h"

#include <gtest/gtest.h>

#include <cstring>

using namespace drum_sim_ode;
using drum_sim_ode_test::description;

namespace
{

// The kit with the snare's surface centre moved by (dx, dy): strokes planned on it land beside the real one.
drum_description::Kit shiftedSnare(double dx, double dy)
{
  std::string text = drum_sim_ode_test::readFile(std::string(DRUM_DESCRIPTION_DIR) + "/config/kit.yaml");
  const std::string from = "position: [0.60, -0.18, -0.18]";
  const std::size_t at = text.find(from);
  if (at == std::string::npos)
    throw std::runtime_error("kit.yaml: the snare position moved; update this test");
  text.replace(at, from.size(),
               "position: [" + std::to_string(0.60 + dx) + ", " + std::to_string(-0.18 + dy) + ", -0.18]");
  return drum_description::Kit::fromString(text, "shifted kit");
}

const DrumSurface& drum(const Simulation& sim, const std::string& code)
{
  for (const DrumSurface& d : sim.world().drums())
    if (d.code == code)
      return d;
  throw std::runtime_error("no drum " + code);
}

// Height of the reference's right tip sphere above the snare at t_ns.
double referenceHeight(const Simulation& sim, int64_t t_ns)
{
  // The reference moves the bodies only through the joints: forward kinematics of the reference angles.
  std::vector<double> q(sim.jointNames().size());
  sim.reference(t_ns, q.data());
  static RobotWorld kinematics(description().urdf, description().kit, WorldParams{});
  kinematics.setPositions(q);
  const DrumSurface& sd = drum(sim, "SD");
  return sd.pose.Inverse(kinematics.tipPosition(1)).z() - kinematics.tips()[1].radius;
}

void runUntil(Simulation& sim, double t)
{
  while (sim.timeNs() < std::llround(t * 1e9))
    sim.step();
}

}  // namespace

TEST(Simulation, StickDrivenOntoTheSnareGivesOneHitAtTheAnalyticCrossing)
{
  Simulation sim(description().urdf, description().kit, description().ready, {});
  sim.setTrajectory(makeDemoTrajectory(description().urdf, description().kit, description().ready, { { 1.5, "SD" } }),
                    0);
  runUntil(sim, 2.5);
  ASSERT_EQ(sim.hits().size(), 1u);
  const DrumHit& hit = sim.hits()[0];
  EXPECT_EQ(hit.drum, "SD");
  EXPECT_EQ(hit.stick, "right");
  // Where the reference tip crosses the surface (bisection over the down stroke).
  int64_t lo = 1400000000, hi = 1500000000;
  ASSERT_GT(referenceHeight(sim, lo), 0.0);
  ASSERT_LT(referenceHeight(sim, hi), 0.0);
  while (hi - lo > 10)
  {
    const int64_t mid = (lo + hi) / 2;
    (referenceHeight(sim, mid) > 0.0 ? lo : hi) = mid;
  }
  std::printf("onset %.6f s, analytic crossing %.6f s: %+.4f ms; speed %.3f m/s\n", hit.stamp_ns * 1e-9, lo * 1e-9,
              (hit.stamp_ns - lo) * 1e-6, hit.speed);
  EXPECT_NEAR(hit.stamp_ns * 1e-9, lo * 1e-9, 1e-4);
  const double reference_speed = (referenceHeight(sim, lo - 500000) - referenceHeight(sim, lo + 500000)) / 1e-3;
  EXPECT_NEAR(hit.speed, reference_speed, 0.02 * reference_speed);
  EXPECT_LT(std::hypot(hit.position.x(), hit.position.y()), 0.01);  // aimed at the centre
}

namespace
{

// Where the reference tip (the sphere's lowest point) first reaches the snare's plane, in the snare's frame.
KDL::Vector referenceCrossing(const JointTrajectory& trajectory, double stroke_time)
{
  Simulation sim(description().urdf, description().kit, description().ready, {});
  sim.setTrajectory(trajectory, 0);
  int64_t lo = std::llround((stroke_time - 0.1) * 1e9), hi = std::llround(stroke_time * 1e9);
  while (hi - lo > 10)
  {
    const int64_t mid = (lo + hi) / 2;
    (referenceHeight(sim, mid) > 0.0 ? lo : hi) = mid;
  }
  std::vector<double> q(sim.jointNames().size());
  sim.reference(hi, q.data());
  RobotWorld kinematics(description().urdf, description().kit, WorldParams{});
  kinematics.setPositions(q);
  return drum(sim, "SD").pose.Inverse(kinematics.tipPosition(1));
}

// A stroke planned so that the reference tip's centre crosses the snare's plane `beyond` metres outside its
// radius (negative: inside), on the side towards the robot.
JointTrajectory strokeBeside(double beyond, double stroke_time)
{
  const double radius = description().kit.find("SD")->radius;
  double shift = radius + beyond;
  for (int iteration = 0; iteration < 6; ++iteration)
  {
    const JointTrajectory t = makeDemoTrajectory(description().urdf, shiftedSnare(-shift, 0.0), description().ready,
                                                 { { stroke_time, "SD" } });
    const KDL::Vector at = referenceCrossing(t, stroke_time);
    const double error = std::hypot(at.x(), at.y()) - (radius + beyond);
    if (std::abs(error) < 2e-4)
      return t;
    shift -= error;
  }
  throw std::runtime_error("strokeBeside did not converge");
}

}  // namespace

TEST(Simulation, NearMissGivesNoHit)
{
  // Strokes whose reference tip crosses the snare's plane 2 cm and 1 cm outside its radius (the sphere's edge
  // 11 mm and 1 mm clear of the surface): no contact, no hit.
  for (const double beyond : { 0.02, 0.01 })
  {
    Simulation sim(description().urdf, description().kit, description().ready, {});
    sim.setTrajectory(strokeBeside(beyond, 1.8), 0);
    int contacts = 0;
    double lowest = 1.0;
    while (sim.timeNs() < 2800000000)
    {
      sim.step();
      contacts += sim.world().contactsInLastStep();
      lowest = std::min(lowest, drum(sim, "SD").pose.Inverse(sim.tipPositions()[1]).z() - sim.world().tips()[1].radius);
    }
    EXPECT_LT(lowest, -0.005) << "the tip sphere should pass well below the snare's plane";
    EXPECT_EQ(contacts, 0);
    EXPECT_TRUE(sim.hits().empty()) << beyond << " m outside: hit at " << sim.hits()[0].stamp_ns * 1e-9;
  }
}

TEST(Simulation, IdenticalRunsAreBitIdentical)
{
  const JointTrajectory trajectory = makeDemoTrajectory(description().urdf, description().kit, description().ready,
                                                        { { 1.5, "SD" }, { 1.5, "HH" }, { 1.8, "SD" } });
  Simulation a(description().urdf, description().kit, description().ready, {});
  Simulation b(description().urdf, description().kit, description().ready, {});
  a.setTrajectory(trajectory, 0);
  b.setTrajectory(trajectory, 0);
  const std::size_t n = a.jointNames().size();
  for (int i = 0; i < 2000; ++i)
  {
    a.step();
    b.step();
    ASSERT_EQ(std::memcmp(a.positions().data(), b.positions().data(), n * sizeof(double)), 0) << "step " << i;
    ASSERT_EQ(std::memcmp(a.velocities().data(), b.velocities().data(), n * sizeof(double)), 0) << "step " << i;
    ASSERT_EQ(std::memcmp(a.efforts().data(), b.efforts().data(), n * sizeof(double)), 0) << "step " << i;
  }
  ASSERT_EQ(a.hits().size(), 3u);
  ASSERT_EQ(b.hits().size(), 3u);
  for (std::size_t k = 0; k < a.hits().size(); ++k)
  {
    EXPECT_EQ(a.hits()[k].stamp_ns, b.hits()[k].stamp_ns);
    EXPECT_EQ(std::memcmp(&a.hits()[k].speed, &b.hits()[k].speed, sizeof(double)), 0);
  }
}

TEST(Simulation, FastPathMovesAsOdeDoes)
{
  SimulationParams ode_only;
  ode_only.fast_path = false;
  Simulation fast(description().urdf, description().kit, description().ready, {});
  Simulation ode(description().urdf, description().kit, description().ready, ode_only);
  const JointTrajectory trajectory =
      makeDemoTrajectory(description().urdf, description().kit, description().ready, { { 1.5, "SD" } });
  fast.setTrajectory(trajectory, 0);
  ode.setTrajectory(trajectory, 0);
  double largest = 0.0, effort = 0.0;
  while (fast.hits().empty())  // free motion up to the strike
  {
    fast.step();
    ode.step();
    for (std::size_t j = 0; j < fast.jointNames().size(); ++j)
    {
      largest = std::max(largest, std::abs(fast.positions()[j] - ode.positions()[j]));
      effort = std::max(effort, std::abs(fast.efforts()[j] - ode.efforts()[j]));
    }
  }
  EXPECT_GT(fast.fastSteps(), 3000u);  // it did take the fast path (3 islands a step)
  EXPECT_LT(largest, 1e-6);
  EXPECT_LT(effort, 1.0);  // N m; ODE leaves the centripetal terms to its drift correction
  runUntil(fast, 2.0);
  runUntil(ode, 2.0);
  ASSERT_EQ(fast.hits().size(), 1u);
  ASSERT_EQ(ode.hits().size(), 1u);
  EXPECT_NEAR(fast.hits()[0].stamp_ns * 1e-9, ode.hits()[0].stamp_ns * 1e-9, 5e-5);
  EXPECT_NEAR(fast.hits()[0].speed, ode.hits()[0].speed, 0.01);
}

TEST(Simulation, ResetReturnsToTheReadyPoseAndKeepsTime)
{
  Simulation sim(description().urdf, description().kit, description().ready, {});
  sim.setTrajectory(makeDemoTrajectory(description().urdf, description().kit, description().ready, { { 1.5, "SD" } }),
                    0);
  runUntil(sim, 1.7);
  ASSERT_FALSE(sim.hits().empty());
  sim.reset();
  EXPECT_EQ(sim.timeNs(), 1700000000);
  EXPECT_TRUE(sim.hits().empty());
  EXPECT_FALSE(sim.hasTrajectory());
  for (std::size_t j = 0; j < sim.jointNames().size(); ++j)
    EXPECT_NEAR(sim.positions()[j], sim.readyPose()[j], 1e-12);
  // A trajectory from the past is refused and changes nothing.
  const JointTrajectory hold{ { "head_pan" }, { TrajectoryPoint{ 100000000, { 0.2 }, {}, {} } } };
  EXPECT_THROW(sim.setTrajectory(hold, 1000000000), TrajectoryError);
  EXPECT_FALSE(sim.hasTrajectory());
  // Joints a trajectory does not name hold their pose.
  sim.setTrajectory(hold, sim.timeNs());
  runUntil(sim, 2.0);
  EXPECT_NEAR(sim.positions()[sim.world().jointIndex("head_pan")], 0.2, 1e-6);
  EXPECT_NEAR(sim.positions()[sim.world().jointIndex("left_e1")], sim.readyPose()[sim.world().jointIndex("left_e1")],
              1e-9);
}

TEST(Simulation, BadReadyPoseIsNamed)
{
  auto ready = description().ready;
  ready.erase("left_w1");
  try
  {
    Simulation sim(description().urdf, description().kit, ready, {});
    FAIL();
  }
  catch (const ModelError& e)
  {
    EXPECT_NE(std::string(e.what()).find("ready_pose/left_w1"), std::string::npos) << e.what();
  }
  ready = description().ready;
  ready["left_e1"] = 3.0;
  EXPECT_THROW(Simulation(description().urdf, description().kit, ready, {}), ModelError);
}

TEST(Simulation, QuickSolverStrikesToo)
{
  SimulationParams params;
  params.world.solver = "quick";
  params.fast_path = false;
  Simulation sim(description().urdf, description().kit, description().ready, params);
  sim.setTrajectory(makeDemoTrajectory(description().urdf, description().kit, description().ready, { { 1.5, "SD" } }),
                    0);
  runUntil(sim, 2.0);
  ASSERT_EQ(sim.hits().size(), 1u);
  EXPECT_NEAR(sim.hits()[0].stamp_ns * 1e-9, 1.4596, 1e-3);
}
