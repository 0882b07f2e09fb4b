// A simple drumming exercise for tests and benchmarks (the real strike planner is drum_motion's): strokes of
// the stick that plays each drum, straight down onto the centre of its surface and back up, the stick keeping
// the attitude it has in the ready pose. Built with KDL inverse kinematics (drum_description::StickChain).
// ROS-free.
#pragma once

#include "drum_sim_ode/joint_trajectory_spline.h"

#include <drum_description/kit.h>

#include <map>
#include <string>
#include <vector>

namespace drum_sim_ode
{

struct DemoStroke
{
  double time = 0.0;  // s after time_from_start 0 at which the stroke's lowest point is reached
  std::string drum;   // kit code; the kit says which stick plays it
};

struct DemoStrokeShape
{
  double lift = 0.06;       // m: the tip waits this high above the surface centre before and after a stroke
  double depth = 0.01;      // m: the reference goes this far below the surface (the drum stops the tip)
  double down_time = 0.10;  // s from the top to the lowest point
  double up_time = 0.10;    // s from the lowest point back to the top
  double settle_time = 0.4; // s from the last stroke's top back to the ready pose
};

// Joint trajectory of both arms (the 14 arm joints, at rest at every point) playing `strokes` in time order.
// ready_pose maps joint names to angles. Throws TrajectoryError when a stroke is unreachable or too close to
// the one before on the same stick.
JointTrajectory makeDemoTrajectory(const std::string& urdf_xml, const drum_description::Kit& kit,
                                   const std::map<std::string, double>& ready_pose,
                                   const std::vector<DemoStroke>& strokes, const DemoStrokeShape& shape = {});

// Ready pose as a map from a ready_pose.yaml text ("joint: angle" lines).
std::map<std::string, double> readyPoseFromYaml(const std::string& yaml_text, const std::string& source);

}  // namespace drum_sim_ode
