#include "drum_description/stick_chain.h"

#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

namespace drum_description
{

namespace
{

// KDL's Rotation::Rot2 and its Rotation and Frame products as its sources write them (frames.cpp, frames.inl): the
// same operations in the same order, so the same bits, but inline. Out of line, with a Frame returned by value at
// each segment, they took more of the planner's forward kinematics than their arithmetic.
inline KDL::Rotation rot2(const KDL::Vector& v, double angle)
{
  const double ct = std::cos(angle), st = std::sin(angle), vt = 1 - ct;
  const double m_vt_0 = vt * v(0), m_vt_1 = vt * v(1), m_vt_2 = vt * v(2);
  const double m_st_0 = v(0) * st, m_st_1 = v(1) * st, m_st_2 = v(2) * st;
  const double m_vt_0_1 = m_vt_0 * v(1), m_vt_0_2 = m_vt_0 * v(2), m_vt_1_2 = m_vt_1 * v(2);
  return KDL::Rotation(ct + m_vt_0 * v(0), -m_st_2 + m_vt_0_1, m_st_1 + m_vt_0_2, m_st_2 + m_vt_0_1, ct + m_vt_1 * v(1),
                       -m_st_0 + m_vt_1_2, -m_st_1 + m_vt_0_2, m_st_0 + m_vt_1_2, ct + m_vt_2 * v(2));
}

inline KDL::Rotation times(const KDL::Rotation& a, const KDL::Rotation& b)
{
  const double* l = a.data;
  const double* r = b.data;
  return KDL::Rotation(l[0] * r[0] + l[1] * r[3] + l[2] * r[6], l[0] * r[1] + l[1] * r[4] + l[2] * r[7],
                       l[0] * r[2] + l[1] * r[5] + l[2] * r[8], l[3] * r[0] + l[4] * r[3] + l[5] * r[6],
                       l[3] * r[1] + l[4] * r[4] + l[5] * r[7], l[3] * r[2] + l[4] * r[5] + l[5] * r[8],
                       l[6] * r[0] + l[7] * r[3] + l[8] * r[6], l[6] * r[1] + l[7] * r[4] + l[8] * r[7],
                       l[6] * r[2] + l[7] * r[5] + l[8] * r[8]);
}

inline KDL::Frame times(const KDL::Frame& a, const KDL::Frame& b)
{
  return KDL::Frame(times(a.M, b.M), a.M * b.p + a.p);
}

bool sameBits(const KDL::Frame& a, const KDL::Frame& b)
{
  return std::memcmp(a.M.data, b.M.data, sizeof a.M.data) == 0 && std::memcmp(a.p.data, b.p.data, sizeof a.p.data) == 0;
}

}  // namespace

KDL::Frame stickFrame(const KDL::Vector& tip, const StickAttitude& a)
{
  const KDL::Vector x(std::cos(a.tilt) * std::cos(a.heading), std::cos(a.tilt) * std::sin(a.heading),
                      -std::sin(a.tilt));
  // The hand's approach axis: perpendicular to the stick in its vertical plane, pointing down.
  const KDL::Vector up(std::sin(a.tilt) * std::cos(a.heading), std::sin(a.tilt) * std::sin(a.heading),
                       std::cos(a.tilt));
  KDL::Vector z = -up;
  z = KDL::Rotation::Rot(x, a.roll) * z;
  const KDL::Vector y = z * x;
  return KDL::Frame(KDL::Rotation(x, y, z), tip);
}

StickChain::StickChain(const std::string& urdf_xml, const std::string& side, const std::string& source,
                       const std::string& base_link)
{
  if (side != "left" && side != "right")
    throw ChainError(source + ": side must be 'left' or 'right', got '" + side + "'");
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(urdf_xml);
  if (!model)
    throw ChainError(source + ": not a valid URDF (urdfdom could not parse it)");
  KDL::Tree tree;
  if (!kdl_parser::treeFromUrdfModel(*model, tree))
    throw ChainError(source + ": kdl_parser could not build a tree from the URDF");
  const std::string tip = side + "_stick_tip";
  if (!tree.getChain(base_link, tip, chain_))
    throw ChainError(source + ": no chain from '" + base_link + "' to '" + tip + "'");
  for (const KDL::Segment& segment : chain_.segments)
  {
    const KDL::Joint& joint = segment.getJoint();
    if (joint.getType() == KDL::Joint::None)
      continue;
    const urdf::JointConstSharedPtr urdf_joint = model->getJoint(joint.getName());
    if (!urdf_joint || !urdf_joint->limits)
      throw ChainError(source + ": joint '" + joint.getName() + "' has no <limit>");
    joint_names_.push_back(joint.getName());
    limits_.push_back({ urdf_joint->limits->lower, urdf_joint->limits->upper, urdf_joint->limits->velocity,
                        urdf_joint->limits->effort });
  }
  // The poses of the fixed segments, and the product up to the first joint, as forward() would work them out at
  // every call (the same operations in the same order: the same values).
  for (const KDL::Segment& segment : chain_.segments)
    fixed_poses_.push_back(segment.pose(0.0));
  // kdl_parser makes a revolute joint RotAxis at its origin's position, with its axis in the parent's frame, scale 1
  // and offset 0, and the segment's frame to the tip from the same origin. KDL keeps the last two to itself: they are
  // taken from the URDF as kdl_parser converts them, and used only where they give KDL's poses to the last bit.
  for (const KDL::Segment& segment : chain_.segments)
  {
    Revolute r;
    const KDL::Joint& joint = segment.getJoint();
    const urdf::JointConstSharedPtr urdf_joint = model->getJoint(joint.getName());
    if (joint.getType() == KDL::Joint::RotAxis && urdf_joint)
    {
      const urdf::Pose& origin = urdf_joint->parent_to_joint_origin_transform;
      r.axis = joint.JointAxis();
      r.origin = joint.JointOrigin();
      // As KDL::Segment's constructor keeps it: the joint's pose at 0, undone, times the frame it was given.
      r.tip = joint.pose(0.0).Inverse() *
              KDL::Frame(
                  KDL::Rotation::Quaternion(origin.rotation.x, origin.rotation.y, origin.rotation.z, origin.rotation.w),
                  KDL::Vector(origin.position.x, origin.position.y, origin.position.z));
      r.same = true;
      for (double q : { 0.0, -0.0, 0.7, -1.3, 2.9, 1e-9 })
        r.same = r.same && sameBits(revolutePose(r, q), segment.pose(q));
    }
    revolute_.push_back(r);
  }
  while (first_joint_segment_ < chain_.segments.size() &&
         chain_.segments[first_joint_segment_].getJoint().getType() == KDL::Joint::None)
    base_to_first_joint_ = base_to_first_joint_ * fixed_poses_[first_joint_segment_++];
}

void StickChain::requireJoints(const KDL::JntArray& q, const char* what) const
{
  if (q.rows() != chain_.getNrOfJoints())
    throw ChainError(std::string(what) + " of " + std::to_string(q.rows()) + " joint values for a chain of " +
                     std::to_string(chain_.getNrOfJoints()) + " joints");
}

inline KDL::Frame StickChain::revolutePose(const Revolute& r, double q) const
{
  return times(KDL::Frame(rot2(r.axis, 1.0 * q + 0.0), r.origin), r.tip);  // Joint::pose's scale * q + offset
}

inline KDL::Frame StickChain::segmentPose(std::size_t i, const KDL::JntArray& q, unsigned int& j) const
{
  // Of a fixed segment, the pose kept from the constructor: the chain's six fixed segments cost a fifth of the
  // planner's forward kinematics.
  const KDL::Segment& segment = chain_.segments[i];
  if (segment.getJoint().getType() == KDL::Joint::None)
    return fixed_poses_[i];
  const double value = q.data(j++);
  return revolute_[i].same ? revolutePose(revolute_[i], value) : segment.pose(value);
}

KDL::Frame StickChain::forward(const KDL::JntArray& q) const
{
  // ChainFkSolverPos_recursive::JntToCart's product, without the copy of the chain its constructor makes: the
  // planner's forward kinematics spent more time allocating and freeing those copies than multiplying.
  requireJoints(q, "forward kinematics");
  KDL::Frame frame = base_to_first_joint_;
  unsigned int j = 0;
  for (std::size_t i = first_joint_segment_; i < chain_.segments.size(); ++i)
    frame = times(frame, segmentPose(i, q, j));
  return frame;
}

Eigen::Matrix3Xd StickChain::tipJacobian(const KDL::JntArray& q, KDL::Frame* tip) const
{
  // ChainJntToJacSolver::JntToJac's operations in its order, less what leaves the linear rows alone: it moves the
  // reference point of all n columns at every segment, the ones still zero too, and works out the fixed segments'
  // poses again. That was a fifth of the planner's instructions, through MotionPrimitives::alongLine.
  requireJoints(q, "Jacobian");
  std::vector<KDL::Twist> columns;
  columns.reserve(size());
  KDL::Frame frame = base_to_first_joint_;  // before the first joint no column is there to move
  unsigned int j = 0;
  for (std::size_t i = first_joint_segment_; i < chain_.segments.size(); ++i)
  {
    const unsigned int joint = j;  // the segment's joint, if it has one (segmentPose moves j past it)
    const KDL::Frame total = times(frame, segmentPose(i, q, j));
    const KDL::Vector shift = total.p - frame.p;
    for (KDL::Twist& column : columns)
      column = column.RefPoint(shift);
    if (j != joint)
      columns.push_back(frame.M * chain_.segments[i].twist(q.data(joint), 1.0));
    frame = total;
  }
  if (tip)
    *tip = frame;
  Eigen::Matrix3Xd jacobian(3, columns.size());
  for (std::size_t j = 0; j < columns.size(); ++j)
    jacobian.col(j) << columns[j].vel.x(), columns[j].vel.y(), columns[j].vel.z();
  return jacobian;
}

KDL::JntArray StickChain::midRange() const
{
  KDL::JntArray q(size());
  for (unsigned int i = 0; i < size(); ++i)
    q(i) = 0.5 * (limits_[i].lower + limits_[i].upper);
  return q;
}

double StickChain::limitClearance(const KDL::JntArray& q) const
{
  double clearance = std::numeric_limits<double>::infinity();
  for (unsigned int i = 0; i < size(); ++i)
    clearance = std::min({ clearance, q(i) - limits_[i].lower, limits_[i].upper - q(i) });
  return clearance;
}

std::optional<KDL::JntArray> StickChain::inverse(const KDL::Frame& target, const KDL::JntArray& seed, double margin,
                                                 int tries) const
{
  KDL::ChainIkSolverPos_LMA solver(chain_, 1e-6, 500, 1e-15);
  std::mt19937 rng(12345);  // fixed: the same target always gives the same answer
  std::optional<KDL::JntArray> best;
  double best_distance = std::numeric_limits<double>::infinity();
  KDL::JntArray start = seed;
  for (int attempt = 0; attempt < tries; ++attempt)
  {
    if (attempt > 0)
      for (unsigned int i = 0; i < size(); ++i)
        start(i) = std::uniform_real_distribution<double>(limits_[i].lower, limits_[i].upper)(rng);
    KDL::JntArray q(size());
    if (solver.CartToJnt(start, target, q) < 0)
      continue;
    for (unsigned int i = 0; i < size(); ++i)  // every Baxter joint spans less than 2 pi
      q(i) = std::remainder(q(i), 2.0 * M_PI);
    const KDL::Twist error = KDL::diff(forward(q), target);
    if (error.vel.Norm() > 1e-4 || error.rot.Norm() > 1e-3 || limitClearance(q) < margin)
      continue;
    double distance = 0.0;
    for (unsigned int i = 0; i < size(); ++i)
      distance += (q(i) - seed(i)) * (q(i) - seed(i));
    if (distance < best_distance)
    {
      best_distance = distance;
      best = q;
    }
  }
  return best;
}

std::optional<StrikePose> mostComfortableStrike(const StickChain& chain, const KDL::Vector& tip, double margin)
{
  std::optional<StrikePose> best;
  const double toward = std::atan2(tip.y(), tip.x());
  for (double tilt : { 0.3, 0.5, 0.7 })
    for (double dh = -0.9; dh <= 0.91; dh += 0.3)
      for (double roll : { -0.3, 0.0, 0.3 })
      {
        const StickAttitude attitude{ tilt, toward + dh, roll };
        const auto q = chain.inverse(stickFrame(tip, attitude), chain.midRange(), margin, 8);
        if (q && (!best || chain.limitClearance(*q) > best->clearance))
          best = StrikePose{ attitude, *q, chain.limitClearance(*q) };
      }
  return best;
}

}  // namespace drum_description
