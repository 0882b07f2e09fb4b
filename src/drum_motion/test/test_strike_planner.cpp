// StrikePlanner: every beat hit exactly on time at its impact speed, by forward kinematics; smooth
// trajectories inside the joint limits from and back to the ready pose; infeasible beats named.
#include "drum_motion/plan_check.h"
#include "fixtures.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <regex>
#include <type_traits>
#include <vector>

using namespace drum_motion;
using drum_description::QuinticSegment;
using test_fixtures::model;
using test_fixtures::planner;
using test_fixtures::tab;

namespace
{
// Both sticks, drum changes, all three marks, a pause.
const char* kGroove =
    "title: groove\ntempo: 60\ngrid: 2\nlead_in: 1.0\n"
    "HH|x-x-X-x-|g-x-----|\n"
    "T1|--------|----x---|\n"
    "SD|--o---O-|--g-----|\n"
    "T2|--------|------x-|\n";

std::string planError(const std::string& text, const PlannerParams& params = test_fixtures::params())
{
  const StrikePlanner p(model(), test_fixtures::primitives(), params);
  try
  {
    p.plan(tab(text, "t.tab"));
  }
  catch (const PlanError& e)
  {
    return e.what();
  }
  return "(no error)";
}
}  // namespace

TEST(StrikePlanner, HitsEveryBeatOnceOnTimeInsideTheLimits)
{
  const drum_tabs::Tab t = tab(kGroove);
  const StrikePlan plan = planner().plan(t);
  const PlanCheckResult fk = test_fixtures::checkEveryWay(plan);
  for (const std::string& problem : fk.problems)
    ADD_FAILURE() << problem;
  EXPECT_EQ(fk.beats, t.beats.size());
  EXPECT_EQ(fk.matched, t.beats.size());
  EXPECT_EQ(fk.hits.size(), t.beats.size());  // never on a drum between beats
  EXPECT_LT(fk.max_timing_error, 1e-5);
  EXPECT_LT(fk.max_speed_error, 1e-6);
  EXPECT_LE(fk.max_velocity_ratio, 1.0);
  EXPECT_LE(fk.max_acceleration_ratio, 1.0);
  EXPECT_GE(fk.min_position_clearance, test_fixtures::params().position_margin - 1e-9);
  // The planned tip dips below the surface only briefly after each beat.
  EXPECT_LT(fk.max_depth, 0.015);
  EXPECT_LT(fk.max_time_inside, 0.15);
  for (const DetectedHit& hit : fk.hits)
    EXPECT_TRUE(hit.through_surface) << hit.drum << " at " << hit.time;
}

TEST(StrikePlanner, ContactMovesTheTipDownAtTheImpactSpeedAndTurnsItUp)
{
  for (const auto& drum : model()->kit().drums())
    for (drum_tabs::Mark mark : kMarks)
    {
      const auto& stroke = planner().stroke(drum.code, mark);
      const Arm& arm = model()->arm(drum.stick);
      const Eigen::Matrix3Xd J = arm.tipJacobian(stroke.contact.q);
      const Eigen::Vector3d v = J * stroke.contact.qd.data;
      const Eigen::Vector3d a = J * stroke.contact.qdd.data;
      const KDL::Vector bias = arm.biasAcceleration(stroke.contact.q, stroke.contact.qd);
      EXPECT_NEAR(stroke.speed, drum_tabs::impactSpeedOf(drum_tabs::velocityOf(mark)), 1e-12);
      EXPECT_NEAR(v.x(), 0.0, 1e-9) << drum.code;
      EXPECT_NEAR(v.y(), 0.0, 1e-9) << drum.code;
      EXPECT_NEAR(v.z(), -stroke.speed, 1e-9) << drum.code;
      EXPECT_NEAR(a.x() + bias.x(), 0.0, 1e-6) << drum.code;
      EXPECT_NEAR(a.y() + bias.y(), 0.0, 1e-6) << drum.code;
      EXPECT_NEAR(a.z() + bias.z(), stroke.deceleration, 1e-6) << drum.code;
      EXPECT_GT(stroke.deceleration, 2.0) << drum.code;
    }
}

TEST(StrikePlanner, StartsAndEndsAtRestInTheReadyPose)
{
  const StrikePlan plan = planner().plan(tab(kGroove));
  for (const StickTrajectory* stick : { &plan.left, &plan.right })
  {
    const Arm& arm = model()->arm(stick->side());
    for (double t : { 0.0, plan.duration })
    {
      KDL::JntArray q, qd, qdd;
      stick->state(t, q, qd, qdd);
      EXPECT_LT((q.data - arm.ready().data).cwiseAbs().maxCoeff(), 1e-12) << stick->side() << " at " << t;
      EXPECT_LT(qd.data.cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_LT(qdd.data.cwiseAbs().maxCoeff(), 1e-12);
    }
  }
  EXPECT_GE(plan.duration, tab(kGroove).duration());
}

TEST(StrikePlanner, SamplesContainEveryContactAndReproduceThePlanByQuinticHermite)
{
  const StrikePlan plan = planner().plan(tab(kGroove));
  const double period = 0.005;
  const auto samples = plan.sample(period);
  ASSERT_GT(samples.size(), 2u);
  EXPECT_EQ(plan.jointNames().size(), 14u);
  EXPECT_EQ(plan.jointNames().front(), "left_s0");
  EXPECT_EQ(plan.jointNames().back(), "right_w2");
  EXPECT_DOUBLE_EQ(samples.front().t, 0.0);
  EXPECT_DOUBLE_EQ(samples.back().t, plan.duration);
  for (const PlannedBeat& beat : plan.beats)
  {
    const bool found = std::any_of(samples.begin(), samples.end(), [&](const TrajectorySample& s) {
      return std::abs(s.t - beat.contact_time) < 1e-12;
    });
    EXPECT_TRUE(found) << "no point at the contact of beat " << beat.index + 1;
  }
  const auto names = plan.jointNames();
  for (std::size_t i = 1; i < samples.size(); ++i)
  {
    const TrajectorySample& a = samples[i - 1];
    const TrajectorySample& b = samples[i];
    ASSERT_GT(b.t - a.t, 1e-4);
    ASSERT_LE(b.t - a.t, 1.25 * period + 1e-9);  // a grid point next to a waypoint gives way to it
    // What the simulator rebuilds between two points is the plan itself.
    const double mid = 0.5 * (a.t + b.t);
    const KDL::JntArray left = plan.left.position(mid), right = plan.right.position(mid);
    for (std::size_t j = 0; j < names.size(); ++j)
    {
      const QuinticSegment hermite(b.t - a.t, { a.q[j], a.qd[j], a.qdd[j] }, { b.q[j], b.qd[j], b.qdd[j] });
      const double planned = j < 7 ? left(j) : right(j - 7);
      ASSERT_NEAR(hermite.position(mid - a.t), planned, 1e-9) << names[j] << " at " << mid;
    }
  }
}

TEST(StrikePlanner, WaypointsJoinWithContinuousPositionVelocityAndAcceleration)
{
  const StrikePlan plan = planner().plan(tab(kGroove));
  for (const StickTrajectory* stick : { &plan.left, &plan.right })
    for (std::size_t k = 1; k < stick->segments().size(); ++k)
      for (std::size_t j = 0; j < stick->segments()[k].size(); ++j)
      {
        const QuinticSegment& before = stick->segments()[k - 1][j];
        const QuinticSegment& after = stick->segments()[k][j];
        const double T = before.duration();
        EXPECT_NEAR(before.position(T), after.position(0.0), 1e-9);
        EXPECT_NEAR(before.velocity(T), after.velocity(0.0), 1e-8);
        EXPECT_NEAR(before.acceleration(T), after.acceleration(0.0), 1e-6);
      }
}

// The planner keeps the poses it lifted over drums for its next plans: a plan must not depend on what came before.
TEST(StrikePlanner, APlanIsTheSameWhateverThePlannerPlannedBefore)
{
  const drum_tabs::Tab changes =
      tab("title: changes\ntempo: 150\ngrid: 4\nlead_in: 0.5\n"
          "SD|------X--------X|---------|\n"
          "HH|---x------------|---------|\n"
          "CC|---------g------|x--------|\n"
          "RC|----------g-----|-----x---|\n"
          "T1|----------------|------x--|\n");
  const StrikePlanner fresh(model(), test_fixtures::primitives(), test_fixtures::params());
  const StrikePlanner used(model(), test_fixtures::primitives(), test_fixtures::params());
  used.plan(tab(kGroove));
  used.plan(changes);
  const std::vector<TrajectorySample> first = fresh.plan(changes).sample(0.005);
  const std::vector<TrajectorySample> again = used.plan(changes).sample(0.005);
  ASSERT_EQ(first.size(), again.size());
  for (std::size_t i = 0; i < first.size(); ++i)
  {
    ASSERT_EQ(first[i].t, again[i].t) << "sample " << i;
    ASSERT_EQ(first[i].q, again[i].q) << "sample " << i;
    ASSERT_EQ(first[i].qd, again[i].qd) << "sample " << i;
  }
}

TEST(StrikePlanner, ABeatTooFastIsNamedWithTheJointAndLimit)
{
  // 32nd notes at 120 bpm on the hi-hat: 0.0625 s per normal stroke, faster than the arm.
  const std::string error = planError("title: fast\ntempo: 120\ngrid: 8\n\nHH|xxxx|\n");
  const std::regex expected(
      R"(t\.tab:5:5: beat 2, HH at 1\.06[23] s, left stick: needs [0-9.]+ rad/s(\^2)? at left_[sew][012], limit [0-9.]+)");
  EXPECT_TRUE(std::regex_match(error, expected)) << error;
}

TEST(StrikePlanner, APlanThatGrazesADrumIsNotSent)
{
  // Near the edge drum_tab limits finds, a planner that checks its candidate motions coarsely (no margin,
  // every 20 ms) accepts motions along which the tip touches a drum besides its beats between its samples
  // (the node sends checkedPlan's plans). Every such tab of a scan of each stick's drum changes in 1 ms steps
  // toward their edge must be refused.
  PlannerParams params = test_fixtures::params();
  params.touch_margin = 0.0;
  params.touch_check_period = 0.02;
  const StrikePlanner touching(model(), test_fixtures::primitives(), params);
  const char* pairs[][2] = { { "RC", "SD" }, { "RC", "T2" }, { "SD", "T2" },
                             { "HH", "T1" }, { "CC", "HH" }, { "CC", "T1" } };
  const auto edgeTab = [](const char* const* pair, double interval) {
    return tab("title: edge\ntempo: " + std::to_string(60.0 / interval) + "\ngrid: 1\nlead_in: 1.0\n" + pair[0] +
                   "|x-x-x-x-|\n" + pair[1] + "|-x-x-x-x|\n",
               "edge.tab");
  };
  const auto plays = [&](const char* const* pair, double interval) {
    try
    {
      touching.plan(edgeTab(pair, interval));
      return true;
    }
    catch (const PlanError&)
    {
      return false;
    }
  };
  int grazing = 0;
  for (const auto& pair : pairs)
  {
    double edge = 1.5, below = 0.1;  // the planner's edge for this pair (plays at edge, not at below), to 5 ms
    while (edge - below > 0.005)
      (plays(pair, 0.5 * (edge + below)) ? edge : below) = 0.5 * (edge + below);
    for (double interval = edge + 0.01; interval >= edge - 0.02; interval -= 0.001)
    {
      const drum_tabs::Tab t = edgeTab(pair, interval);
      StrikePlan plan;
      try
      {
        plan = touching.plan(t);
      }
      catch (const PlanError&)
      {
        continue;
      }
      if (test_fixtures::checkEveryWay(plan).ok())
        continue;
      ++grazing;
      try
      {
        checkedPlan(touching, t);
        ADD_FAILURE() << "checkedPlan sent a plan that grazes a drum: " << pair[0] << "-" << pair[1] << " every "
                      << interval << " s";
      }
      catch (const PlanError& e)
      {
        EXPECT_EQ(std::string(e.what()).rfind("edge.tab: ", 0), 0u) << e.what();
      }
    }
  }
  std::printf("drum changes near the edge that the planner accepts but graze a drum (all refused): %d\n", grazing);
  RecordProperty("grazing_plans_found", grazing);
  EXPECT_GT(grazing, 0) << "the scan found no grazing plan: it tested nothing";
  EXPECT_NO_THROW(checkedPlan(touching, tab(kGroove)));
}

TEST(DrummerModel, TheLeverArmsBoundTheTipSpeed)
{
  for (const char* side : { "left", "right" })
  {
    const Arm& arm = model()->arm(side);
    ASSERT_EQ(arm.leverArms().size(), arm.size());
    std::srand(7);
    const auto uniform = [] { return std::rand() / static_cast<double>(RAND_MAX); };
    double tightest = 0.0;  // the largest share of its bound a tip speed reached
    for (int trial = 0; trial < 500; ++trial)
    {
      KDL::JntArray q(arm.size());
      Eigen::VectorXd qd(arm.size());
      double bound = 0.0;
      for (unsigned int j = 0; j < arm.size(); ++j)
      {
        const JointLimits& l = arm.limits()[j];
        q(j) = l.lower + uniform() * (l.upper - l.lower);
        qd(j) = (2.0 * uniform() - 1.0) * l.velocity;
        bound += std::abs(qd(j)) * arm.leverArms()[j];
      }
      const double speed = (arm.tipJacobian(q) * qd).norm();
      EXPECT_LE(speed, bound + 1e-12) << side << " trial " << trial;
      tightest = std::max(tightest, speed / bound);
    }
    EXPECT_GT(tightest, 0.5) << side << ": the bound is far looser than it need be";
  }
}

TEST(Waypoint, AMoveHandsTheJointValuesOverAndAVectorThatGrowsMovesThem)
{
  static_assert(std::is_nothrow_move_constructible_v<Waypoint>, "a growing vector would copy its waypoints");
  Waypoint w;
  w.t = 1.5;
  w.q.resize(7);
  w.qd.resize(7);
  w.qdd.resize(7);
  for (unsigned int j = 0; j < 7; ++j)
  {
    w.q(j) = j;
    w.qd(j) = 10.0 + j;
    w.qdd(j) = 20.0 + j;
  }
  const Waypoint copy = w;
  const double* values = w.q.data.data();
  std::vector<Waypoint> path;
  path.push_back(std::move(w));
  EXPECT_EQ(path.back().q.data.data(), values);  // handed over, not copied
  for (int i = 0; i < 100; ++i)
    path.push_back(copy);
  EXPECT_EQ(path.front().q.data.data(), values);  // moved with the vector's storage
  EXPECT_EQ(path.front().t, 1.5);
  EXPECT_EQ(path.front().q.data, copy.q.data);
  EXPECT_EQ(path.front().qd.data, copy.qd.data);
  EXPECT_EQ(path.front().qdd.data, copy.qdd.data);
}

TEST(TipReach, TheTipMovesLessThanTheClearanceBeforeItsTime)
{
  const StrikePlan plan = planner().plan(tab(kGroove));
  for (const StickTrajectory* stick : { &plan.left, &plan.right })
  {
    const Arm& arm = model()->arm(stick->side());
    const TipReach reach(arm, *stick);
    double fastest = 0.0;  // one bound for the whole trajectory: what the per-segment bounds improve on
    for (const auto& segment : stick->segments())
    {
      double speed = 0.0;
      for (unsigned int j = 0; j < arm.size(); ++j)
        speed += segment[j].maxAbsVelocity() * arm.leverArms()[j];
      fastest = std::max(fastest, speed);
    }
    const double step = 2e-3;
    std::vector<KDL::Vector> tips;
    for (double t = 0.0; t <= stick->endTime(); t += step)
      tips.push_back(arm.tipFrame(stick->position(t)).p);
    int longer = 0;  // times the per-segment bounds reach past the single one
    for (std::size_t i = 0; i < tips.size(); i += 5)
      for (double clearance : { 0.005, 0.03, 0.2 })
      {
        const double t = i * step, until = reach.clearUntil(t, clearance);
        for (std::size_t k = i; k < tips.size() && k * step < until; ++k)
          ASSERT_LT((tips[k] - tips[i]).Norm(), clearance) << stick->side() << " from " << t << " s at " << k * step;
        longer += until > t + (clearance - 1e-6) / fastest + step;
      }
    EXPECT_GT(longer, 0) << stick->side() << ": the bounds per segment skip no more than one bound would";
  }
}

TEST(StrikePlanner, ABeatBeforeTheStickCanGetThereIsNamed)
{
  const std::string error = planError("title: early\ntempo: 60\ngrid: 1\nlead_in: 0.1\nSD|x|\n");
  EXPECT_EQ(error.rfind("t.tab:5:4: beat 1, SD at 0.100 s, right stick: needs ", 0), 0u) << error;
}

TEST(StrikePlanner, TimeAdvancePlansEveryContactThatMuchEarlier)
{
  PlannerParams params = test_fixtures::params();
  params.time_advance = 0.004;
  const StrikePlanner early(model(), test_fixtures::primitives(), params);
  const drum_tabs::Tab t = tab(kGroove);
  const PlanCheckResult fk = checkPlan(*model(), early.plan(t));
  ASSERT_TRUE(fk.ok()) << fk.problems.front();
  for (const DetectedHit& hit : fk.hits)
  {
    const bool matches = std::any_of(t.beats.begin(), t.beats.end(), [&](const drum_tabs::TabBeat& b) {
      return b.drum == hit.drum && std::abs(hit.time - (b.time - 0.004)) < 1e-5;
    });
    EXPECT_TRUE(matches) << hit.drum << " at " << hit.time;
  }
}

TEST(StrikePlanner, ExtraDepthAimsTheContactBelowTheSurface)
{
  PlannerParams params = test_fixtures::params();
  params.extra_depth = 0.003;
  const StrikePlanner deep(model(), test_fixtures::primitives(), params);
  const auto& stroke = deep.stroke("SD", drum_tabs::Mark::Normal);
  const drum_description::Drum& sd = *model()->kit().find("SD");
  const KDL::Vector tip = model()->drumFrame(sd).Inverse() * model()->arm("right").tipFrame(stroke.contact.q).p;
  EXPECT_NEAR(tip.z(), model()->arm("right").tipRadius() - 0.003, 1e-8);
  const StrikePlan plan = deep.plan(tab(kGroove));
  const PlanCheckResult fk = checkPlan(*model(), plan);
  EXPECT_TRUE(fk.ok()) << (fk.problems.empty() ? "" : fk.problems.front());
  for (const PlannedBeat& beat : plan.beats)
  {
    EXPECT_LT(beat.surface_time, beat.contact_time);
    EXPECT_GT(beat.surface_time, beat.contact_time - 0.03);
  }
}

TEST(PlannerParams, BadValuesAndKeysAreNamed)
{
  PlannerParams params;
  EXPECT_THROW(params.set("velocity_scale", 1.5), std::invalid_argument);
  EXPECT_THROW(params.set("sample_period", 0.0), std::invalid_argument);
  EXPECT_THROW(params.set("no_such", 1.0), std::invalid_argument);
  try
  {
    PlannerParams::fromYaml("sample_period: 0.005\nswing: 1\n", "planner.yaml");
    FAIL() << "no error";
  }
  catch (const std::invalid_argument& e)
  {
    EXPECT_EQ(std::string(e.what()).rfind("planner.yaml:2:1: unknown planner parameter 'swing'", 0), 0u) << e.what();
  }
  // The committed file holds every parameter at a valid value, and the node's own keys.
  const PlannerParams committed = test_fixtures::params();
  EXPECT_DOUBLE_EQ(committed.time_advance, 0.0);
  EXPECT_DOUBLE_EQ(committed.extra_depth, 0.0);
}
