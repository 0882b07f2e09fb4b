#include "drum_motion/drummer_model.h"

#include "drum_description/description.h"

#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>
#include <kdl/chainjnttojacdotsolver.hpp>
#include <kdl/jntarrayvel.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace drum_motion
{

namespace
{
// The tip sphere: the collision sphere on <side>_stick centred where <side>_stick_tip is attached.
double tipSphereRadius(const std::string& urdf_xml, const std::string& side, const std::string& source)
{
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(urdf_xml);
  if (!model)
    throw ModelError(source + ": not a valid URDF");
  const std::string stick = side + "_stick";
  const urdf::LinkConstSharedPtr link = model->getLink(stick);
  const urdf::JointConstSharedPtr tip = model->getJoint(side + "_stick_tip");
  if (!link || !tip)
    throw ModelError(source + ": no link '" + stick + "' with a fixed joint '" + side + "_stick_tip'");
  const urdf::Vector3& at = tip->parent_to_joint_origin_transform.position;
  for (const urdf::CollisionSharedPtr& collision : link->collision_array)
  {
    if (!collision || !collision->geometry || collision->geometry->type != urdf::Geometry::SPHERE)
      continue;
    const urdf::Vector3& c = collision->origin.position;
    if (std::hypot(c.x - at.x, c.y - at.y, c.z - at.z) < 1e-6)
      return std::static_pointer_cast<const urdf::Sphere>(collision->geometry)->radius;
  }
  throw ModelError(source + ": link '" + stick + "' has no collision sphere centred on '" + side + "_stick_tip'");
}
}  // namespace

Arm::Arm(const std::string& urdf_xml, const std::string& side, const std::string& source,
         const std::map<std::string, double>& ready_pose, const std::map<std::string, double>& max_acceleration)
  : side_(side)
  , chain_(urdf_xml, side, source)
{
  ready_.resize(chain_.size());
  for (unsigned int i = 0; i < chain_.size(); ++i)
  {
    const std::string& name = chain_.jointNames()[i];
    const auto& urdf_limit = chain_.limits()[i];
    const auto acc = max_acceleration.find(name);
    if (acc == max_acceleration.end() || !(acc->second > 0.0))
      throw ModelError("joint_limits: no positive max_acceleration for joint '" + name + "'");
    if (!(urdf_limit.velocity > 0.0))
      throw ModelError(source + ": joint '" + name + "' has no positive velocity limit");
    limits_.push_back({ name, urdf_limit.lower, urdf_limit.upper, urdf_limit.velocity, acc->second });
    const auto ready = ready_pose.find(name);
    if (ready == ready_pose.end())
      throw ModelError("ready_pose: no value for joint '" + name + "'");
    if (ready->second < urdf_limit.lower || ready->second > urdf_limit.upper)
      throw ModelError("ready_pose: " + name + " = " + std::to_string(ready->second) + " is outside its limits");
    ready_(i) = ready->second;
  }
  tip_radius_ = tipSphereRadius(urdf_xml, side, source);
  // A revolute joint turns its segment's tip about a point `origin` of the segment's base frame; every segment after
  // it moves its own tip at most |tip - origin| + |origin| from its base. Summed from the tip back.
  const KDL::Chain& kdl = chain_.chain();
  double beyond = 0.0;  // the most the chain's tip can be from the tip of the segment being looked at
  for (int k = static_cast<int>(kdl.getNrOfSegments()) - 1; k >= 0; --k)
  {
    const KDL::Segment& segment = kdl.getSegment(static_cast<unsigned int>(k));
    const KDL::Vector origin =
        segment.getJoint().getType() == KDL::Joint::None ? KDL::Vector::Zero() : segment.getJoint().JointOrigin();
    const double to_tip = (segment.getFrameToTip().p - origin).Norm();
    if (segment.getJoint().getType() != KDL::Joint::None)
    {
      if (segment.getJoint().getType() > KDL::Joint::RotZ)  // RotAxis, RotX, RotY, RotZ come first
        throw ModelError(source + ": joint '" + segment.getJoint().getName() + "' of the " + side +
                         " arm is not revolute");
      lever_arms_.insert(lever_arms_.begin(), to_tip + beyond);
    }
    beyond += to_tip + origin.Norm();
  }
}

KDL::Vector Arm::biasAcceleration(const KDL::JntArray& q, const KDL::JntArray& qd) const
{
  KDL::ChainJntToJacDotSolver solver(chain_.chain());  // hybrid: base frame, reference point at the tip
  KDL::Twist jdot_qdot;
  solver.JntToJacDot(KDL::JntArrayVel(q, qd), jdot_qdot);
  return jdot_qdot.vel;
}

DrummerModel::DrummerModel(const std::string& urdf_xml, const std::string& urdf_source,
                           const drum_description::Kit& kit, const std::map<std::string, double>& ready_pose,
                           const std::map<std::string, double>& max_acceleration)
  : kit_(kit)
  , left_(std::make_shared<Arm>(urdf_xml, "left", urdf_source, ready_pose, max_acceleration))
  , right_(std::make_shared<Arm>(urdf_xml, "right", urdf_source, ready_pose, max_acceleration))
{
}

DrummerModel DrummerModel::fromFiles(const std::string& urdf_path, const std::string& kit_path,
                                     const std::string& ready_pose_path, const std::string& joint_limits_path)
{
  const drum_description::Description d =
      drum_description::loadDescriptionFiles(urdf_path, kit_path, ready_pose_path, joint_limits_path);
  return DrummerModel(d.urdf, d.urdf_source, d.kit, d.ready_pose, d.max_acceleration);
}

const Arm& DrummerModel::arm(const std::string& side) const
{
  if (side == "left")
    return *left_;
  if (side == "right")
    return *right_;
  throw ModelError("no arm '" + side + "' (left or right)");
}

KDL::Frame DrummerModel::drumFrame(const drum_description::Drum& drum) const
{
  return KDL::Frame(KDL::Rotation::RPY(drum.rpy[0], drum.rpy[1], drum.rpy[2]),
                    KDL::Vector(drum.position[0], drum.position[1], drum.position[2]));
}

void writeTextFileAtomically(const std::string& path, const std::string& text)
{
  const std::string partial = path + ".partial";
  {
    std::ofstream file(partial);
    file << text;
    if (!file.flush())
      throw std::runtime_error(partial + ": cannot write");
  }
  if (std::rename(partial.c_str(), path.c_str()) != 0)
    throw std::runtime_error(path + ": cannot rename " + partial + " to it");
}

}  // namespace drum_motion
