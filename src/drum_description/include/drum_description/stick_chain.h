// Kinematics of one arm from the base frame to its stick tip, with KDL (kdl_parser) from the URDF.
// ROS-free: the caller passes the URDF text. Shared by the reachability test and drum_motion.
#pragma once

#include "drum_description/error.h"

#include <kdl/chain.hpp>
#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>

#include <Eigen/Core>

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace drum_description
{

using ChainError = drum_description::Error<struct ChainErrorTag>;

struct JointLimit
{
  double lower = 0.0;
  double upper = 0.0;
  double velocity = 0.0;
  double effort = 0.0;
};

// How the stick meets a surface: the stick's x axis (toward the tip) points `heading` radians around
// the base z axis and `tilt` radians below the horizontal; `roll` turns the hand about the stick.
struct StickAttitude
{
  double tilt = 0.0;
  double heading = 0.0;
  double roll = 0.0;
};

// The stick-tip frame for a tip at `tip` with the given attitude.
KDL::Frame stickFrame(const KDL::Vector& tip, const StickAttitude& attitude);

class StickChain
{
public:
  // side is "left" or "right"; `source` names the URDF in error messages.
  StickChain(const std::string& urdf_xml, const std::string& side, const std::string& source = "robot_description",
             const std::string& base_link = "base");

  const KDL::Chain& chain() const { return chain_; }
  const std::vector<std::string>& jointNames() const { return joint_names_; }
  const std::vector<JointLimit>& limits() const { return limits_; }
  unsigned int size() const { return chain_.getNrOfJoints(); }

  // forward and tipJacobian: not for two threads at once, as KDL's joints are not (they keep their last pose).
  KDL::Frame forward(const KDL::JntArray& q) const;
  // The tip's linear velocity per unit rate of each joint (3 x n; base frame, reference point at the tip): the top
  // rows of KDL::ChainJntToJacSolver's Jacobian, to the last bit. `tip`, when given, gets forward(q), worked out on
  // the way.
  Eigen::Matrix3Xd tipJacobian(const KDL::JntArray& q, KDL::Frame* tip = nullptr) const;

  // Inverse kinematics for a full tip frame. Tries `seed` first, then deterministic pseudo-random seeds
  // inside the limits; returns the solution closest to `seed` whose joints are all at least `margin` rad
  // inside their limits and whose tip is within 0.1 mm / 1 mrad of the target, or nothing.
  std::optional<KDL::JntArray> inverse(const KDL::Frame& target, const KDL::JntArray& seed, double margin,
                                       int tries = 40) const;

  // Middle of every joint's range.
  KDL::JntArray midRange() const;
  // Smallest distance of any joint to its nearer limit (negative when outside).
  double limitClearance(const KDL::JntArray& q) const;

private:
  void requireJoints(const KDL::JntArray& q, const char* what) const;  // ChainError unless one value per joint
  // Segment i's pose, at the value of joint j when it has one (then j moves on to the next joint).
  KDL::Frame segmentPose(std::size_t i, const KDL::JntArray& q, unsigned int& j) const;

  // A revolute segment's pose, KDL's Joint::pose then Segment::pose written out: Rot2(axis, q) at `origin`, times the
  // joint-to-tip frame kdl_parser gave it.
  struct Revolute
  {
    KDL::Vector axis, origin;
    KDL::Frame tip;
    bool same = false;  // its poses are KDL's to the last bit (checked in the constructor); else KDL's own are used
  };
  KDL::Frame revolutePose(const Revolute& r, double q) const;

  KDL::Chain chain_;
  std::vector<std::string> joint_names_;
  std::vector<JointLimit> limits_;
  std::vector<KDL::Frame> fixed_poses_;  // per segment: its pose, for the fixed ones (joint None)
  std::vector<Revolute> revolute_;       // per segment
  std::size_t first_joint_segment_ = 0;
  KDL::Frame base_to_first_joint_ = KDL::Frame::Identity();  // the fixed segments before it
};

// A way to put the stick tip on a point with the stick pointing down, and the joint angles that do it.
struct StrikePose
{
  StickAttitude attitude;
  KDL::JntArray q;
  double clearance = 0.0;  // smallest distance of a joint to its limit (rad)
};

// Searches stick attitudes (tilt below the horizontal, heading around the direction from the base to
// the point, roll about the stick) for the one whose IK solution stays farthest from every joint limit.
// Deterministic; nothing when no attitude keeps `margin` rad from every limit.
std::optional<StrikePose> mostComfortableStrike(const StickChain& chain, const KDL::Vector& tip, double margin);

}  // namespace drum_description
