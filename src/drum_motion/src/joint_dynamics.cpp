#include "drum_motion/joint_dynamics.h"

#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>
#include <kdl/chaindynparam.hpp>
#include <kdl/jntspaceinertiamatrix.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace drum_motion
{

std::vector<DerivedAcceleration> deriveAccelerationLimits(const KDL::Chain& chain,
                                                          const std::vector<std::string>& joints,
                                                          const std::vector<double>& efforts,
                                                          const std::vector<KDL::JntArray>& configurations,
                                                          const AccelerationDerivation& options)
{
  const unsigned int n = chain.getNrOfJoints();
  if (joints.size() != n || efforts.size() != n)
    throw std::invalid_argument("deriveAccelerationLimits: " + std::to_string(n) + " joints in the chain, " +
                                std::to_string(joints.size()) + " names and " + std::to_string(efforts.size()) +
                                " efforts");
  if (configurations.empty())
    throw std::invalid_argument("deriveAccelerationLimits: no configurations");
  if (!(options.torque_margin >= 1.0) || !(options.rounding > 0.0))
    throw std::invalid_argument("deriveAccelerationLimits: torque_margin must be >= 1 and rounding > 0");
  std::vector<DerivedAcceleration> out(n);
  for (unsigned int i = 0; i < n; ++i)
  {
    if (!(efforts[i] > 0.0))
      throw std::invalid_argument("deriveAccelerationLimits: joint '" + joints[i] + "' has no positive effort limit");
    out[i].joint = joints[i];
    out[i].effort = efforts[i];
    out[i].max_acceleration = std::numeric_limits<double>::infinity();
  }
  // The gravity vector does not enter the inertia matrix; ChainDynParam only wants one.
  KDL::ChainDynParam dynamics(chain, KDL::Vector(0.0, 0.0, -9.81));
  KDL::JntSpaceInertiaMatrix mass(n);
  for (std::size_t k = 0; k < configurations.size(); ++k)
  {
    const KDL::JntArray& q = configurations[k];
    if (q.rows() != n)
      throw std::invalid_argument("deriveAccelerationLimits: configuration " + std::to_string(k) + " has " +
                                  std::to_string(q.rows()) + " joints, the chain " + std::to_string(n));
    if (dynamics.JntToMass(q, mass) < 0)
      throw std::invalid_argument("deriveAccelerationLimits: KDL could not compute the inertia at configuration " +
                                  std::to_string(k));
    // The inertia each joint's motor turns, M_ii(q): its effort over it, with the margin, at the worst
    // configuration.
    for (unsigned int i = 0; i < n; ++i)
    {
      const double limit = efforts[i] / (options.torque_margin * mass(i, i));
      if (mass(i, i) > out[i].inertia)
        out[i].inertia = mass(i, i);
      if (limit < out[i].max_acceleration)
      {
        out[i].max_acceleration = limit;
        out[i].configuration = k;
      }
    }
  }
  // Rounded down: each limit stays within what every configuration allows.
  for (DerivedAcceleration& d : out)
  {
    const double rounded = std::floor(d.max_acceleration / options.rounding) * options.rounding;
    if (rounded > 0.0)
      d.max_acceleration = rounded;
  }
  return out;
}

std::vector<KDL::JntArray> kitConfigurations(const DrummerModel& model, const std::string& side)
{
  return MotionPrimitives::candidateContacts(model, side, MotionPrimitives::Options{});
}

namespace
{
// head_pan turns the head alone: its one-joint chain from the base, with its URDF effort limit.
DerivedAcceleration headPan(const std::string& urdf_xml, const AccelerationDerivation& options)
{
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(urdf_xml);
  KDL::Tree tree;
  KDL::Chain chain;
  if (!model || !kdl_parser::treeFromUrdfModel(*model, tree) || !model->getJoint("head_pan") ||
      !model->getJoint("head_pan")->limits)
    throw std::invalid_argument("the URDF has no head_pan joint with limits");
  const std::string head = model->getJoint("head_pan")->child_link_name;
  if (!tree.getChain("base", head, chain))
    throw std::invalid_argument("the URDF has no chain from 'base' to '" + head + "'");
  return deriveAccelerationLimits(chain, { "head_pan" }, { model->getJoint("head_pan")->limits->effort },
                                  { KDL::JntArray(chain.getNrOfJoints()) }, options)
      .front();
}
}  // namespace

std::string jointLimitsYaml(const DrummerModel& model, const std::string& urdf_xml,
                            const AccelerationDerivation& options)
{
  std::ostringstream out;
  char buf[256];
  std::snprintf(buf, sizeof buf, "%.2f", options.torque_margin);
  out << "# Acceleration limits for planning (rad/s^2), in MoveIt's joint_limits.yaml layout. The URDF holds the\n"
         "# position, velocity and effort limits of Baxter; Baxter publishes no acceleration limits, so these are\n"
         "# derived from the URDF's inertias and effort limits (drum_motion::deriveAccelerationLimits, KDL's\n"
         "# ChainDynParam): each joint's effort limit over the largest inertia its motor turns (M_ii of the\n"
         "# joint-space inertia matrix) among the configurations the kit may need (the contact pose of every stick\n"
         "# attitude make_primitives chooses among, on every drum of the arm's stick), divided by a margin of "
      << buf
      << ": the rest of the torque\n"
         "# is left to the coupling with the arm's other joints, the velocity terms and the motors' correction of\n"
         "# tracking error. Gravity takes nothing: the simulator compensates it on top of the effort limit, as\n"
         "# Baxter does. Rounded down to "
      << options.rounding
      << " rad/s^2; each line's comment: effort / inertia.\n"
         "# Written by `rosrun drum_motion make_joint_limits`; do not edit (test_joint_limits checks it).\n"
         "joint_limits:\n";
  const auto line = [&](const DerivedAcceleration& d) {
    std::snprintf(buf, sizeof buf,
                  "  %-9s {has_acceleration_limits: true, max_acceleration: %.1f}  # %.0f N m / %.4f kg m^2\n",
                  (d.joint + ":").c_str(), d.max_acceleration, d.effort, d.inertia);
    out << buf;
  };
  for (const Arm* arm : { &model.left(), &model.right() })
  {
    std::vector<double> efforts;
    for (const auto& limit : arm->chain().limits())
      efforts.push_back(limit.effort);
    for (const DerivedAcceleration& d : deriveAccelerationLimits(
             arm->chain().chain(), arm->chain().jointNames(), efforts, kitConfigurations(model, arm->side()), options))
      line(d);
  }
  line(headPan(urdf_xml, options));
  return out.str();
}

}  // namespace drum_motion
