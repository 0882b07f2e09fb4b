// The drummer's description files, loaded once per test program.
#pragma once

#include "drum_sim_ode/demo_trajectory.h"

#include <drum_description/description.h>
#include <drum_description/kit.h>

#include <map>
#include <stdexcept>
#include <string>

namespace drum_sim_ode_test
{

inline std::string readFile(const std::string& path)
{
  return drum_description::readTextFile(path, "file");
}

struct Description
{
  std::string urdf;
  drum_description::Kit kit;
  std::map<std::string, double> ready;
};

inline const Description& description()
{
  static const Description d = [] {
    const std::string dir = DRUM_DESCRIPTION_DIR;
    Description out;
    out.urdf = readFile(dir + "/urdf/drummer.urdf");
    out.kit = drum_description::Kit::fromFile(dir + "/config/kit.yaml");
    out.ready = drum_description::readReadyPoseFile(std::string(DRUM_SIM_ODE_DIR) + "/test/fixtures/ready_pose.yaml");
    return out;
  }();
  return d;
}

}  // namespace drum_sim_ode_test
