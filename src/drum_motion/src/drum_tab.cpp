// drum_tab: the tab tool (the format is docs/contract.md's).
//   drum_tab check FILE      validate and plan a tab (no ROS master needed); prints a summary, exits non-zero
//                            with the parser's or the planner's message when it cannot be played
//   drum_tab beats FILE      the beats as CSV: time,drum,stick,velocity
//   drum_tab limits          the fastest single-stroke interval per drum and mark the planner can play
//   drum_tab trajectory FILE the planned joint trajectory as CSV (t, then q of the 14 joints)
// Options (defaults: the files of drum_description and drum_motion): --urdf --kit --ready --limits
// --primitives --params (the planner parameters, config/planner.yaml).
#include "drum_motion/plan_check.h"
#include "drum_motion/strike_planner.h"
#include "drum_tabs/tab.h"
#include "package_paths.h"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>

using namespace drum_motion;

namespace
{

const char* kUsage =
    "usage: drum_tab check FILE [-v] [options]  validate and plan a tab; a summary (-v: and every hit found by\n"
    "                                           forward kinematics), or the error and exit 1\n"
    "       drum_tab beats FILE [--kit FILE]     the tab's beats as CSV: time,drum,stick,velocity\n"
    "       drum_tab limits [--yaml] [options]  the fastest intervals the planner plays: single strokes per\n"
    "                                           drum and mark, changes between two drums (--yaml: as YAML)\n"
    "       drum_tab trajectory FILE [options]  the planned trajectory as CSV: t and the 14 joint angles\n"
    "options: --urdf FILE --kit FILE --ready FILE --limits FILE (drum_description's by default),\n"
    "         --primitives FILE --params FILE (drum_motion's config/primitives.yaml and config/planner.yaml)\n";

struct Files
{
  std::map<std::string, std::string> paths{ { "--urdf", descriptionFile("urdf/drummer.urdf") },
                                            { "--kit", descriptionFile("config/kit.yaml") },
                                            { "--ready", descriptionFile("config/ready_pose.yaml") },
                                            { "--limits", descriptionFile("config/joint_limits.yaml") },
                                            { "--primitives", motionFile("config/primitives.yaml") },
                                            { "--params", motionFile("config/planner.yaml") } };
  const std::string& operator[](const std::string& key) const { return paths.at(key); }
};

StrikePlanner makePlanner(const Files& files)
{
  auto model = std::make_shared<const DrummerModel>(
      DrummerModel::fromFiles(files["--urdf"], files["--kit"], files["--ready"], files["--limits"]));
  return StrikePlanner(model, MotionPrimitives::fromFile(files["--primitives"]),
                       PlannerParams::fromFile(files["--params"]));
}

int check(const std::string& path, const Files& files, bool verbose)
{
  const StrikePlanner planner = makePlanner(files);
  const drum_tabs::Tab tab = drum_tabs::parseTabFile(path, planner.model().kit());
  const StrikePlan plan = planner.plan(tab);
  const PlanCheckResult fk = checkPlan(planner.model(), plan);

  std::printf("%s: \"%s\", %g bpm, grid %d, %zu beats, %.3f s (trajectory %.3f s)\n", path.c_str(), tab.title.c_str(),
              tab.tempo, tab.grid, tab.beats.size(), tab.duration(), plan.duration);
  std::printf("  beats per drum:");
  for (const auto& drum : planner.model().kit().drums())
  {
    std::size_t count = 0;
    for (const drum_tabs::TabBeat& b : tab.beats)
      count += b.drum == drum.code;
    if (count)
      std::printf(" %s %zu", drum.code.c_str(), count);
  }
  std::printf("\n  fastest interval per stick:");
  for (const std::string side : { "left", "right" })
  {
    const drum_tabs::TabBeat* previous = nullptr;
    double fastest = INFINITY, at = 0.0;
    for (const drum_tabs::TabBeat& b : tab.beats)
      if (b.stick == side)
      {
        if (previous && b.time - previous->time < fastest)
        {
          fastest = b.time - previous->time;
          at = b.time;
        }
        previous = &b;
      }
    if (std::isfinite(fastest))
      std::printf(" %s %.3f s (at %.3f s)", side.c_str(), fastest, at);
    else
      std::printf(" %s -", side.c_str());
  }
  std::printf("\n  plan (by forward kinematics): %zu/%zu beats hit on time, max error %.3g us, mean %.3g us\n",
              fk.matched, fk.beats, 1e6 * fk.max_timing_error, 1e6 * fk.mean_timing_error);
  std::printf("  joint use: position margin %.3f rad (%s), velocity %.0f%% (%s), acceleration %.0f%% (%s)\n",
              fk.min_position_clearance, fk.min_position_joint.c_str(), 100.0 * fk.max_velocity_ratio,
              fk.max_velocity_joint.c_str(), 100.0 * fk.max_acceleration_ratio, fk.max_acceleration_joint.c_str());
  std::printf("  planned tip below the surface after a beat: at most %.1f mm for %.0f ms\n", 1000.0 * fk.max_depth,
              1000.0 * fk.max_time_inside);
  if (verbose)
  {
    std::printf(
        "  hits by forward kinematics: time (s), drum, stick, through the surface, speed (m/s), dip (mm), "
        "inside (ms)\n");
    for (const DetectedHit& h : fk.hits)
      std::printf("    %.6f %s %-5s %s %.3f %.1f %.0f\n", h.time, h.drum.c_str(), h.stick.c_str(),
                  h.through_surface ? "top " : "side", h.speed, 1000.0 * h.depth, 1000.0 * h.time_inside);
  }
  if (!fk.ok())
  {
    for (const std::string& problem : fk.problems)
      std::fprintf(stderr, "%s: %s\n", path.c_str(), problem.c_str());
    return 1;
  }
  return 0;
}

int beats(const std::string& path, const Files& files)
{
  const drum_tabs::Tab tab = drum_tabs::parseTabFile(path, drum_description::Kit::fromFile(files["--kit"]));
  std::printf("time,drum,stick,velocity\n");
  for (const drum_tabs::TabBeat& b : tab.beats)
    std::printf("%.6f,%s,%s,%.2f\n", b.time, b.drum.c_str(), b.stick.c_str(), b.velocity);
  return 0;
}

// A tab of `count` strokes every `interval` seconds, alternating between two drums of one stick (the
// same drum twice for single strokes), built directly (not from text).
drum_tabs::Tab strokes(const drum_description::Drum& drum, const drum_description::Drum& other, drum_tabs::Mark mark,
                       double interval, int count, double lead_in = 1.0)
{
  drum_tabs::Tab tab;
  tab.source = "(limits)";
  tab.title = "single strokes";
  tab.tempo = 60.0 / interval;
  tab.grid = 1;
  tab.lead_in = lead_in;
  tab.cells = static_cast<std::size_t>(count);
  for (int k = 0; k < count; ++k)
  {
    drum_tabs::TabBeat b;
    b.cell = static_cast<std::size_t>(k);
    b.time = tab.timeOfCell(b.cell);
    b.drum = k % 2 ? other.code : drum.code;
    b.stick = drum.stick;
    b.mark = mark;
    b.velocity = drum_tabs::velocityOf(mark);
    tab.beats.push_back(b);
  }
  return tab;
}

// The smallest whole millisecond in [0.02, 3] s at which `tab_of(value)` plays (feasibility grows with the
// value): bisection to 0.5 ms, then rounded up and confirmed by playing the rounded value itself, since
// these figures are published (stroke_limits.yaml) and a tab written at one must play, whereas one rounded
// to the nearest ms can lie just below the edge. Infinity when even 3 s is too fast.
template <typename TabOf>
double smallestFeasible(const StrikePlanner& planner, TabOf tab_of)
{
  // Played as the node and `drum_tab check` play a tab: planned, then checked by forward kinematics.
  const auto feasible = [&](double value) {
    try
    {
      checkedPlan(planner, tab_of(value));
      return true;
    }
    catch (const PlanError&)
    {
      return false;
    }
  };
  double lo = 0.02, hi = 3.0;  // infeasible at lo, feasible at hi
  if (!feasible(hi))
    return INFINITY;
  while (hi - lo > 5e-4)
    (feasible(0.5 * (lo + hi)) ? hi : lo) = 0.5 * (lo + hi);
  double ms = std::ceil(1000.0 * hi - 1e-6);
  while (!feasible(ms / 1000.0) && ms < 3000.0)
    ++ms;
  return ms / 1000.0;
}

double fastestInterval(const StrikePlanner& planner, const drum_description::Drum& a, const drum_description::Drum& b,
                       drum_tabs::Mark mark)
{
  return smallestFeasible(planner, [&](double interval) { return strokes(a, b, mark, interval, 8); });
}

// How soon after the start a stick can strike this drum, leaving the ready pose: the loudest mark's time.
double earliestFirstBeat(const StrikePlanner& planner, const drum_description::Drum& drum)
{
  double earliest = 0.0;
  for (drum_tabs::Mark mark : kMarks)
    earliest =
        std::max(earliest,
                 smallestFeasible(planner, [&](double lead_in) { return strokes(drum, drum, mark, 1.0, 1, lead_in); }));
  return earliest;
}

int limits(const Files& files, bool yaml)
{
  const StrikePlanner planner = makePlanner(files);
  const auto& kit = planner.model().kit();
  if (yaml)
  {
    std::printf(
        "# The fastest intervals (s) the strike planner plays: 8 strokes in a row on one drum per loudness\n"
        "# mark, and normal strokes alternating between two drums of a stick; each rounded up to the ms and\n"
        "# played at that value as `drum_tab check` plays a tab. Written by `rosrun drum_motion drum_tab\n"
        "# limits --yaml`; random_tab draws its tabs within them (test_stroke_limits.py plays each).\n");
    std::printf("single_stroke:\n");
    for (const auto& drum : kit.drums())
    {
      std::printf("  %s: {", drum.code.c_str());
      for (drum_tabs::Mark mark : kMarks)
        std::printf("%s%s: %.3f", mark == drum_tabs::Mark::Ghost ? "" : ", ", drum_tabs::nameOf(mark),
                    fastestInterval(planner, drum, drum, mark));
      std::printf("}\n");
    }
    std::printf("drum_change:\n");
    for (const auto& a : kit.drums())
      for (const auto& b : kit.drums())
        if (a.stick == b.stick && a.code < b.code)
          std::printf("  %s-%s: %.3f\n", a.code.c_str(), b.code.c_str(),
                      fastestInterval(planner, a, b, drum_tabs::Mark::Normal));
    std::printf("first_beat:  # the earliest time of a stick's first beat on each drum, from the ready pose\n");
    for (const auto& drum : kit.drums())
      std::printf("  %s: %.3f\n", drum.code.c_str(), earliestFirstBeat(planner, drum));
    return 0;
  }
  std::printf("joint limits the planner plays within: velocity (rad/s, the URDF) / acceleration (rad/s^2, %s)\n",
              files["--limits"].c_str());
  for (const Arm* arm : { &planner.model().left(), &planner.model().right() })
  {
    for (const JointLimits& joint : arm->limits())
      std::printf("  %s %g/%g", joint.name.c_str(), joint.velocity, joint.acceleration);
    std::printf("\n");
  }
  std::printf(
      "natural strokes per mark: down (start -> contact) / up (dip bottom -> end) durations (s), impact speed\n"
      "(m/s), upward tip acceleration through the contact (m/s^2), planned dip below the surface (mm)\n");
  for (const auto& drum : kit.drums())
  {
    std::printf("%-4s %-6s", drum.code.c_str(), drum.stick.c_str());
    for (drum_tabs::Mark mark : kMarks)
    {
      const auto& s = planner.stroke(drum.code, mark);
      std::printf("  %s %.3f/%.3f %.2f %.1f %.1f", drum_tabs::nameOf(mark), s.down_time, s.up_time, s.speed,
                  s.deceleration, 1000.0 * s.dip);
    }
    std::printf("\n");
  }
  std::printf("fastest single-stroke interval the planner can play (s; strokes per second), 8 strokes in a row\n");
  std::printf("%-4s %-6s %16s %16s %16s\n", "drum", "stick", "ghost", "normal", "accent");
  for (const auto& drum : kit.drums())
  {
    std::printf("%-4s %-6s", drum.code.c_str(), drum.stick.c_str());
    for (drum_tabs::Mark mark : kMarks)
    {
      const double fastest = fastestInterval(planner, drum, drum, mark);
      if (std::isfinite(fastest))
        std::printf("    %.3f (%4.2f/s)", fastest, 1.0 / fastest);
      else
        std::printf(" %16s", "none");
    }
    std::printf("\n");
  }
  std::printf("fastest interval between normal strokes alternating between two drums of a stick (s)\n");
  for (const auto& a : kit.drums())
    for (const auto& b : kit.drums())
      if (a.stick == b.stick && a.code < b.code)
        std::printf("%s <-> %s (%s stick): %.3f\n", a.code.c_str(), b.code.c_str(), a.stick.c_str(),
                    fastestInterval(planner, a, b, drum_tabs::Mark::Normal));
  return 0;
}

int trajectory(const std::string& path, const Files& files)
{
  const StrikePlanner planner = makePlanner(files);
  const StrikePlan plan = planner.plan(drum_tabs::parseTabFile(path, planner.model().kit()));
  std::printf("t");
  for (const std::string& name : plan.jointNames())
    std::printf(",%s", name.c_str());
  std::printf("\n");
  for (const TrajectorySample& s : plan.sample(planner.params().sample_period))
  {
    std::printf("%.6f", s.t);
    for (double q : s.q)
      std::printf(",%.6f", q);
    std::printf("\n");
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv)
{
  if (argc < 2 || std::string(argv[1]) == "-h" || std::string(argv[1]) == "--help")
  {
    std::cout << kUsage;
    return argc < 2 ? 2 : 0;
  }
  const std::string command = argv[1];
  Files files;
  std::string file;
  bool verbose = false, yaml = false;
  for (int i = 2; i < argc; ++i)
  {
    const std::string arg = argv[i];
    if (arg == "-v" || arg == "--verbose")
      verbose = true;
    else if (arg == "--yaml")
      yaml = true;
    else if (files.paths.count(arg) && i + 1 < argc)
      files.paths[arg] = argv[++i];
    else if (arg.rfind("--", 0) != 0 && file.empty())
      file = arg;
    else
    {
      std::cerr << "drum_tab: unexpected argument '" << arg << "'\n" << kUsage;
      return 2;
    }
  }
  const bool needs_file = command != "limits";
  if (needs_file == file.empty() ||
      (command != "check" && command != "beats" && command != "limits" && command != "trajectory"))
  {
    std::cerr << kUsage;
    return 2;
  }
  try
  {
    if (command == "check")
      return check(file, files, verbose);
    if (command == "beats")
      return beats(file, files);
    if (command == "limits")
      return limits(files, yaml);
    return trajectory(file, files);
  }
  catch (const std::exception& e)
  {
    std::cerr << e.what() << "\n";
    return 1;
  }
}
