// A simple drumming exercise for tests and benchmarks (the real strike planner is drum_motion's): wrist
// strokes of the stick that plays each drum onto the centre of its surface. The stick touches the centre in
// its ready-pose attitude where it can, or else in the nearest attitude (turned about the vertical, tilted)
// whose stroke stays inside the joint limits (KDL inverse kinematics, drum_description::StickChain); the top of
// the stroke is that pose with the wrist (w1) raised by `lift_angle`, the bottom that pose with the wrist lowered
// so far that the reference tip would be `depth` below the surface. ROS-free.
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
  double lift_angle = 0.3;        // rad the wrist (w1) is raised at the top of a stroke
  double tip_radius = 0.009;      // m, the stick's tip sphere in the URDF
  double depth = 0.01;            // m: the reference goes this far below the surface (the drum stops the tip)
  double down_time = 0.1;         // s from the top to the lowest point
  double up_time = 0.1;           // s from the lowest point back to the top
  double max_acceleration = 4.0;  // rad/s^2 of any joint when a stick moves between drums (sets the time)
  double min_travel_time = 0.3;   // s at least for such a move
};

// Joint trajectory of both arms (the 14 arm joints) playing `strokes`: each stick rests (zero velocity) at the
// top of a stroke, at the bottom and in the ready pose, through which it moves from one drum to another and to
// which it returns after its last stroke; the two sticks' timelines are merged exactly (a quintic
// split at a point is the same quintic). ready_pose maps joint names to angles. Throws TrajectoryError when a
// stroke is unreachable or comes too soon after the one before on the same stick.
JointTrajectory makeDemoTrajectory(const std::string& urdf_xml, const drum_description::Kit& kit,
                                   const std::map<std::string, double>& ready_pose,
                                   const std::vector<DemoStroke>& strokes, const DemoStrokeShape& shape = {});

// The bench groove of bench/sim: each stick plays four strokes on a drum, 4 strokes a second, then moves on
// through the kit (SD HH T2 T1 RC CC) while the other stick plays; a group every 1.7 s, about `seconds` long.
std::vector<DemoStroke> benchGroove(double seconds);

}  // namespace drum_sim_ode
