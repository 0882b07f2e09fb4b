// Where the command-line tools find drum_description's and drum_motion's files by default: through
// roslib when the workspace is sourced, else where they were at build time.
#pragma once

#include <ros/package.h>

#include <cstdlib>
#include <string>

namespace drum_motion
{

inline std::string packageDir(const std::string& package, const char* build_time_dir)
{
  // rospack complains on stderr about packages it cannot find, so it is only asked in a sourced workspace.
  const char* path = std::getenv("ROS_PACKAGE_PATH");
  const std::string found = path && *path ? ros::package::getPath(package) : std::string();
  return found.empty() ? std::string(build_time_dir) : found;
}

inline std::string descriptionFile(const std::string& relative)
{
  return packageDir("drum_description", DRUM_DESCRIPTION_DIR) + "/" + relative;
}

inline std::string motionFile(const std::string& relative)
{
  return packageDir("drum_motion", DRUM_MOTION_DIR) + "/" + relative;
}

}  // namespace drum_motion
