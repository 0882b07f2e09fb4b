#include "drum_description/description.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <sstream>

namespace drum_description
{
namespace
{

const char* const kLoadedBy = "drum_description/launch/description.launch loads it";

std::string at(const std::string& path, const YAML::Mark& mark)
{
  return path + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
}

// The number of a YAML scalar, finite and (where `positive`) above zero; errors name the file and the place.
double yamlNumber(const YAML::Node& value, const std::string& path, const std::string& what, bool positive)
{
  double x;
  try
  {
    x = value.as<double>();
  }
  catch (const YAML::Exception&)
  {
    throw DescriptionError(at(path, value.Mark()) + ": " + what + " must be a number");
  }
  if (!std::isfinite(x) || (positive && !(x > 0.0)))
    throw DescriptionError(at(path, value.Mark()) + ": " + what + " must be a " + (positive ? "positive" : "finite") +
                           " number");
  return x;
}

}  // namespace

std::string readTextFile(const std::string& path, const std::string& what)
{
  std::ifstream in(path);
  if (!in)
    throw DescriptionError(path + ": cannot open the " + what);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::map<std::string, double> readReadyPoseFile(const std::string& path)
{
  std::map<std::string, double> pose;
  try
  {
    const YAML::Node root = YAML::LoadFile(path);
    if (!root.IsMap())
      throw DescriptionError(path + ": expected a map joint name -> radians");
    for (const auto& entry : root)
    {
      const std::string joint = entry.first.as<std::string>();
      pose[joint] = yamlNumber(entry.second, path, "the angle of '" + joint + "'", false);
    }
  }
  catch (const YAML::Exception& e)
  {
    throw DescriptionError(at(path, e.mark) + ": " + e.msg);
  }
  return pose;
}

std::map<std::string, double> readAccelerationLimitsFile(const std::string& path)
{
  std::map<std::string, double> limits;
  try
  {
    const YAML::Node root = YAML::LoadFile(path)["joint_limits"];
    if (!root || !root.IsMap())
      throw DescriptionError(path + ": expected a 'joint_limits' map");
    for (const auto& entry : root)
      if (entry.second["max_acceleration"])
      {
        const std::string joint = entry.first.as<std::string>();
        limits[joint] = yamlNumber(entry.second["max_acceleration"], path, "max_acceleration of '" + joint + "'", true);
      }
  }
  catch (const YAML::Exception& e)
  {
    throw DescriptionError(at(path, e.mark) + ": " + e.msg);
  }
  return limits;
}

Description loadDescriptionFiles(const std::string& urdf_path, const std::string& kit_path,
                                 const std::string& ready_pose_path, const std::string& joint_limits_path)
{
  Description d;
  d.urdf = readTextFile(urdf_path, "URDF");
  d.urdf_source = urdf_path;
  d.kit = Kit::fromFile(kit_path);
  d.ready_pose = readReadyPoseFile(ready_pose_path);
  if (!joint_limits_path.empty())
    d.max_acceleration = readAccelerationLimitsFile(joint_limits_path);
  return d;
}

Description loadDescription(const Parameters& global, bool with_joint_limits)
{
  Description d;
  d.urdf = global.requiredText("robot_description", kLoadedBy);
  d.urdf_source = global.where("robot_description");
  if (d.urdf.find_first_not_of(" \t\r\n") == std::string::npos)
    throw DescriptionError(d.urdf_source + " is empty (" + kLoadedBy + ")");
  d.kit = Kit::fromString(global.requiredText("kit_description", kLoadedBy), "kit_description");

  const std::vector<std::string> joints = global.children("ready_pose");
  if (joints.empty() || global.has("ready_pose"))
    throw DescriptionError(global.where("ready_pose") +
                           " is missing or not a map joint -> angle (description.launch loads config/ready_pose.yaml)");
  for (const std::string& joint : joints)
  {
    const std::string name = "ready_pose/" + joint;
    if (!global.has(name))
      throw DescriptionError(global.where(name) + " must be a number");
    d.ready_pose[joint] = global.number(name, 0.0, -INFINITY, INFINITY);
  }

  if (with_joint_limits)
    for (const std::string& joint : global.children("joint_limits"))
    {
      const std::string name = "joint_limits/" + joint + "/max_acceleration";
      if (!global.has(name))
        continue;
      const double a = global.number(name, 0.0, 0.0, INFINITY);
      if (!(a > 0.0))
        throw DescriptionError(global.where(name) + " must be positive");
      d.max_acceleration[joint] = a;
    }
  return d;
}

}  // namespace drum_description
