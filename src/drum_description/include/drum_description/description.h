// The description every program of the workspace starts from: the URDF text, the kit, the ready pose and
// the joints' acceleration limits, loaded and checked in one place, from the parameter server's values
// (what description.launch loads) or from drum_description's files. ROS-free. Every error names the
// parameter or the file, the place in it and the problem.
#pragma once

#include "drum_description/error.h"
#include "drum_description/kit.h"
#include "drum_description/parameters.h"

#include <map>
#include <stdexcept>
#include <string>

namespace drum_description
{

// A problem with a description file or parameter; what() names it.
using DescriptionError = drum_description::Error<struct DescriptionErrorTag>;

struct Description
{
  std::string urdf;         // the URDF text
  std::string urdf_source;  // where it came from, for messages: "parameter /robot_description" or a path
  Kit kit;
  std::map<std::string, double> ready_pose;        // joint -> rad
  std::map<std::string, double> max_acceleration;  // joint -> rad/s^2, the joints that have one
};

// From `global` (parameters read in the node's namespace): robot_description and kit_description (strings),
// ready_pose/<joint> (numbers; at least one) and, where `with_joint_limits`, joint_limits/<joint>/max_acceleration
// (positive numbers; joints without one are left out).
Description loadDescription(const Parameters& global, bool with_joint_limits = true);

// From files: the URDF, kit.yaml, ready_pose.yaml and, unless `joint_limits_path` is empty, joint_limits.yaml.
Description loadDescriptionFiles(const std::string& urdf_path, const std::string& kit_path,
                                 const std::string& ready_pose_path, const std::string& joint_limits_path);

// ready_pose.yaml: a map joint name -> radians.
std::map<std::string, double> readReadyPoseFile(const std::string& path);
// joint_limits.yaml (MoveIt's layout): max_acceleration per joint, for the joints that have one.
std::map<std::string, double> readAccelerationLimitsFile(const std::string& path);
// The whole file; "PATH: cannot open the WHAT" where it cannot be read.
std::string readTextFile(const std::string& path, const std::string& what);

}  // namespace drum_description
