// make_primitives [--urdf F] [--kit F] [--ready F] [--limits F] [--out F] [--ready-out F]: regenerates
// the motion primitives (config/primitives.yaml by default) with KDL from the robot and the kit, checks
// them by forward kinematics and writes them atomically (FILE.partial, then renamed); with --ready-out,
// also a ready pose among them (drum_description's config/ready_pose.yaml layout).
#include "drum_motion/motion_primitives.h"
#include "package_paths.h"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

using namespace drum_motion;

int main(int argc, char** argv)
{
  std::map<std::string, std::string> files{ { "--urdf", descriptionFile("urdf/drummer.urdf") },
                                            { "--kit", descriptionFile("config/kit.yaml") },
                                            { "--ready", descriptionFile("config/ready_pose.yaml") },
                                            { "--limits", descriptionFile("config/joint_limits.yaml") },
                                            { "--out", motionFile("config/primitives.yaml") },
                                            { "--ready-out", "" } };
  for (int i = 1; i < argc; ++i)
  {
    const std::string arg = argv[i];
    if (arg == "-h" || arg == "--help")
    {
      std::cout << "usage: make_primitives [--urdf FILE] [--kit FILE] [--ready FILE] [--limits FILE] [--out FILE]\n"
                   "                       [--ready-out FILE]\n"
                   "Regenerates the strike planner's motion primitives (start, contact and end pose of every\n"
                   "drum) with KDL from the robot and kit (about a minute), and writes them to --out (default:\n"
                   "drum_motion/config/primitives.yaml). --ready-out FILE also writes a ready pose among them,\n"
                   "each tip 0.15 m above the middle of its drums, in drum_description's ready_pose.yaml layout.\n";
      return 0;
    }
    if (!files.count(arg) || i + 1 >= argc)
    {
      std::cerr << "make_primitives: unknown option or missing value: " << arg << " (see --help)\n";
      return 2;
    }
    files[arg] = argv[++i];
  }
  try
  {
    const DrummerModel model =
        DrummerModel::fromFiles(files["--urdf"], files["--kit"], files["--ready"], files["--limits"]);
    const auto started = std::chrono::steady_clock::now();
    const MotionPrimitives primitives = MotionPrimitives::generate(model, MotionPrimitives::Options{});
    primitives.verify(model);
    writeTextFileAtomically(files["--out"], primitives.toYaml());
    std::cout << "wrote " << primitives.all().size() << " motion primitives to " << files["--out"] << " in "
              << std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count() << " s\n";
    if (!files["--ready-out"].empty())
    {
      std::ostringstream text;
      text << "# The pose the drummer holds between trials and where every trajectory starts and ends: each stick\n"
              "# tip 0.15 m above the middle of its drums, among the strike planner's motion primitives (the mean\n"
              "# of their start poses, moved with KDL until the tip is there), so that every drum is a short\n"
              "# move away. Written by `rosrun drum_motion make_primitives --ready-out FILE`.\n"
              "# Loaded under the parameter namespace `ready_pose` (a map joint name -> radians).\n"
              "head_pan: 0.0\n";
      char line[96];
      const auto ready = primitives.readyPose(model);
      for (const Arm* arm : { &model.left(), &model.right() })
        for (const JointLimits& joint : arm->limits())
        {
          std::snprintf(line, sizeof line, "%s: %.4f\n", joint.name.c_str(), ready.at(joint.name));
          text << line;
        }
      writeTextFileAtomically(files["--ready-out"], text.str());
      std::cout << "wrote the ready pose to " << files["--ready-out"] << "\n";
    }
    return 0;
  }
  catch (const std::exception& e)
  {
    std::cerr << "make_primitives: " << e.what() << "\n";
    return 1;
  }
}
