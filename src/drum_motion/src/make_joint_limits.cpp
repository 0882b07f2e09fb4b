// make_joint_limits [--urdf F] [--kit F] [--ready F] [--limits F] [--out F]: derives every
// joint's acceleration limit from the URDF's inertias and effort limits over the configurations the kit
// may need (drum_motion::jointLimitsYaml) and writes drum_description's config/joint_limits.yaml atomically.
// --limits is only read to build the model (its values do not enter the derivation).
#include "drum_description/description.h"
#include "drum_motion/joint_dynamics.h"
#include "package_paths.h"

#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>

using namespace drum_motion;

int main(int argc, char** argv)
{
  std::map<std::string, std::string> files{ { "--urdf", descriptionFile("urdf/drummer.urdf") },
                                            { "--kit", descriptionFile("config/kit.yaml") },
                                            { "--ready", descriptionFile("config/ready_pose.yaml") },
                                            { "--limits", descriptionFile("config/joint_limits.yaml") },
                                            { "--out", descriptionFile("config/joint_limits.yaml") } };
  for (int i = 1; i < argc; ++i)
  {
    const std::string arg = argv[i];
    if (arg == "-h" || arg == "--help")
    {
      std::cout << "usage: make_joint_limits [--urdf F] [--kit F] [--ready F] [--limits F] [--out F]\n"
                   "Derives every joint's acceleration limit from the URDF's inertias and effort limits (KDL's\n"
                   "ChainDynParam) over the contact poses the primitives choose among (about a minute), and\n"
                   "writes --out (default: drum_description/config/joint_limits.yaml). Then regenerate the\n"
                   "primitives, the ready pose and the stroke limits (drum_motion's README).\n";
      return 0;
    }
    if (!files.count(arg) || i + 1 >= argc)
    {
      std::cerr << "make_joint_limits: unknown option or missing value: " << arg << " (see --help)\n";
      return 2;
    }
    files[arg] = argv[++i];
  }
  try
  {
    const std::string urdf = drum_description::readTextFile(files["--urdf"], "URDF");
    const DrummerModel model =
        DrummerModel::fromFiles(files["--urdf"], files["--kit"], files["--ready"], files["--limits"]);
    const std::string text = jointLimitsYaml(model, urdf);
    writeTextFileAtomically(files["--out"], text);
    std::cout << text;
    return 0;
  }
  catch (const std::exception& e)
  {
    std::cerr << "make_joint_limits: " << e.what() << "\n";
    return 1;
  }
}
