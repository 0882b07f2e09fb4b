// The robot and kit as the planner sees them: both arms' KDL chains to their stick tips, every joint's
// position, velocity and acceleration limits, the ready pose, the drums' frames and the tip sphere.
// ROS-free: built from the same texts the node reads from the parameter server.
#pragma once

#include "drum_description/error.h"
#include "drum_description/kit.h"
#include "drum_description/stick_chain.h"

#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>

#include <cmath>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace drum_motion
{

// The length of a vector. (KDL::Vector::Norm returns 0 for vectors shorter than a micrometre, too
// coarse for the sub-micrometre tip positions the planner works with.)
inline double length(const KDL::Vector& v)
{
  return std::sqrt(KDL::dot(v, v));
}

using ModelError = drum_description::Error<struct ModelErrorTag>;

struct JointLimits
{
  std::string name;
  double lower = 0.0;
  double upper = 0.0;
  double velocity = 0.0;      // rad/s, from the URDF
  double acceleration = 0.0;  // rad/s^2, from joint_limits/<joint>/max_acceleration
};

// One arm from the base to its stick tip.
class Arm
{
public:
  Arm(const std::string& urdf_xml, const std::string& side, const std::string& source,
      const std::map<std::string, double>& ready_pose, const std::map<std::string, double>& max_acceleration);

  const std::string& side() const { return side_; }
  const drum_description::StickChain& chain() const { return chain_; }
  unsigned int size() const { return chain_.size(); }
  const std::vector<JointLimits>& limits() const { return limits_; }
  const KDL::JntArray& ready() const { return ready_; }
  double tipRadius() const { return tip_radius_; }
  // For each joint, the farthest the tip can be from its axis in any configuration (m): the tip moves at most
  // sum_j |q̇_j| * leverArms()[j].
  const std::vector<double>& leverArms() const { return lever_arms_; }

  KDL::Frame tipFrame(const KDL::JntArray& q) const { return chain_.forward(q); }
  // 3 x n: the tip's linear velocity per unit rate of each joint (StickChain::tipJacobian).
  Eigen::Matrix3Xd tipJacobian(const KDL::JntArray& q, KDL::Frame* tip = nullptr) const
  {
    return chain_.tipJacobian(q, tip);
  }
  // The tip's linear acceleration not caused by q̈: J̇(q, q̇) q̇.
  KDL::Vector biasAcceleration(const KDL::JntArray& q, const KDL::JntArray& qd) const;

private:
  std::string side_;
  drum_description::StickChain chain_;
  std::vector<JointLimits> limits_;
  KDL::JntArray ready_;
  double tip_radius_ = 0.0;
  std::vector<double> lever_arms_;
};

class DrummerModel
{
public:
  // `ready_pose` maps joint names to radians, `max_acceleration` joint names to rad/s^2; every arm joint
  // must be in both. Sources name the texts in error messages.
  DrummerModel(const std::string& urdf_xml, const std::string& urdf_source, const drum_description::Kit& kit,
               const std::map<std::string, double>& ready_pose, const std::map<std::string, double>& max_acceleration);

  // The files of drum_description: urdf/drummer.urdf, config/kit.yaml, config/ready_pose.yaml,
  // config/joint_limits.yaml (any path may be replaced), through drum_description::loadDescriptionFiles.
  static DrummerModel fromFiles(const std::string& urdf_path, const std::string& kit_path,
                                const std::string& ready_pose_path, const std::string& joint_limits_path);

  const drum_description::Kit& kit() const { return kit_; }
  const Arm& arm(const std::string& side) const;
  const Arm& left() const { return *left_; }
  const Arm& right() const { return *right_; }

  // The drum's frame in the base frame: origin at the surface centre, z along the surface normal.
  KDL::Frame drumFrame(const drum_description::Drum& drum) const;

private:
  drum_description::Kit kit_;
  std::shared_ptr<const Arm> left_, right_;
};

// (drum_description/description.h reads drum_description's files: readTextFile, readReadyPoseFile,
// readAccelerationLimitsFile.)
// Writes PATH.partial, then renames it to PATH: a failed run never leaves a half-written file under the final name.
void writeTextFileAtomically(const std::string& path, const std::string& text);

}  // namespace drum_motion
