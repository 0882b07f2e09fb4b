// The drummer's URDF as rigid bodies, before any physics (ROS-free, ODE-free): every revolute (or continuous)
// joint moves one body; a link fixed to its parent is merged into its parent's body (masses and inertias added
// with the parallel-axis theorem), and links fixed to the base are the static environment. Each body's frame has
// the orientation of the link its joint moves and its origin at the merged centre of mass. RobotWorld builds its
// ODE world from this tree.
#pragma once

#include "drum_description/error.h"

#include <kdl/frames.hpp>

#include <array>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace drum_sim_ode
{

// A problem in the robot or kit description or a parameter; what() names the source.
using ModelError = drum_description::Error<struct ModelErrorTag>;

struct VisualShape
{
  enum class Type
  {
    Box,       // size = x, y, z
    Cylinder,  // size = radius, length (along z)
    Sphere     // size = radius
  };
  Type type = Type::Box;
  std::array<double, 3> size{};
  KDL::Frame origin;  // in the link frame
  std::array<float, 4> rgba{ 0.6f, 0.6f, 0.6f, 1.0f };
};

struct LinkInfo
{
  std::string name;
  int body = -1;       // index into bodies(); -1 for a link fixed to the base
  KDL::Frame pose;     // in its body's frame, or in the base frame when static
  std::string parent;  // parent link ("" for the root)
  int joint = -1;      // index into joints() of the revolute joint that moves it; -1 when fixed to its parent
  KDL::Frame origin;   // parent link frame to this link's frame (at angle 0)
  std::vector<VisualShape> visuals;
};

struct BodyInfo
{
  std::string link;                // the link its joint moves
  std::vector<std::string> links;  // that link and every link fixed to it
  double mass = 0.0;
  KDL::Vector com;  // centre of mass in `link`'s frame (the body's origin)
};

struct JointInfo
{
  std::string name;
  std::string parent_link;
  std::string child_link;
  KDL::Frame origin;  // parent link frame to joint frame at angle 0
  KDL::Vector axis;   // unit axis in the joint frame
  bool continuous = false;
  double lower = 0.0;  // rad (continuous: -inf)
  double upper = 0.0;  // rad (continuous: +inf)
  double velocity_limit = 0.0;
  double effort_limit = 0.0;  // N m
  int body = -1;              // the body it moves
  int parent_body = -1;       // the body it hangs from; -1 for the static base
};

struct StickTip
{
  std::string stick;  // left | right
  std::string link;   // <stick>_stick_tip
  int body = -1;
  KDL::Vector position;  // centre of the tip sphere in its body's frame
  double radius = 0.0;
};

// The merged tree, depth first from the root, the longest chains (the arms) first.
struct BodyTree
{
  std::string base_link;
  std::vector<LinkInfo> links;                      // pose: in its body's frame (static links: the base frame)
  std::vector<BodyInfo> bodies;                     // mass and centre of mass merged
  std::vector<std::array<double, 9>> body_inertia;  // per body: inertia about the COM in the body frame
  std::vector<JointInfo> joints;
  std::vector<int> parent_joint_of_body;  // per body: the joint that moves it
  std::vector<KDL::Frame> zero_pose;      // per link: in the base frame with every joint at angle 0
  std::map<std::string, int> link_index;  // link name -> index into links
  std::vector<StickTip> tips;             // left, right: the collision sphere centred on <stick>_stick_tip
};

// Throws ModelError naming `source` for a URDF that does not parse, has a joint other than fixed, revolute or
// continuous, a zero axis, a revolute joint without limits or with lower above upper, a moving body without
// mass, or no stick tip (link <stick>_stick_tip, moving, with a collision sphere centred on it).
BodyTree buildBodyTree(const std::string& urdf_xml, const std::string& source);

}  // namespace drum_sim_ode
