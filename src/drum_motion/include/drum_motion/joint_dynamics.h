// Joint acceleration limits from the robot's own dynamics: what each joint's URDF effort limit can give
// against the inertia it turns, over the configurations the kit needs.
// Baxter publishes no acceleration limits; these replace a guess by the inertia of the URDF. ROS-free.
//
// The simulator's joint motors (drum_sim_ode's JointPositionController) spend their whole effort limit on
// following the plan and add gravity compensation on top of it, as Baxter's gravity model does, so the
// gravity load takes nothing from the budget here. What remains is M(q) q̈ plus the velocity terms
// (Coriolis, centrifugal) and the motors' error correction. A joint's limit is its effort over the inertia
// its own motor turns (M_ii), divided by a margin that leaves the rest of the torque to the off-diagonal
// coupling with the other joints, the velocity terms and the correction: the planner moves the tip mostly
// with the light wrist, so the heavy joints rarely accelerate at their limits together (the strokes and
// drum changes at the published limits are played through the simulator, whose motors keep the URDF's
// effort limits, to show the margin holds).
#pragma once

#include "drum_motion/motion_primitives.h"

#include <kdl/chain.hpp>
#include <kdl/jntarray.hpp>

#include <map>
#include <string>
#include <vector>

namespace drum_motion
{

struct DerivedAcceleration
{
  std::string joint;
  double effort = 0.0;            // N m, the URDF effort limit
  double inertia = 0.0;           // kg m^2, the largest M_ii over the configurations
  double max_acceleration = 0.0;  // rad/s^2, effort / (margin * inertia), rounded down
  std::size_t configuration = 0;  // index of the configuration that sets it
};

struct AccelerationDerivation
{
  // The share of a joint's effort its own inertia may take is 1 / torque_margin.
  double torque_margin = 2.0;
  // The limits are rounded down to this step (rad/s^2), so that a small change of the configurations (the
  // primitives move with the limits) leaves the file as it is.
  double rounding = 1.0;
};

// For every joint i of `chain`: min over the configurations q of effort_i / (torque_margin * M_ii(q)),
// with M(q) the joint-space inertia (KDL::ChainDynParam), rounded down to `rounding`.
// Throws std::invalid_argument on an empty configuration list, a size mismatch or a non-positive effort.
std::vector<DerivedAcceleration> deriveAccelerationLimits(const KDL::Chain& chain,
                                                          const std::vector<std::string>& joints,
                                                          const std::vector<double>& efforts,
                                                          const std::vector<KDL::JntArray>& configurations,
                                                          const AccelerationDerivation& options = {});

// The configurations of one arm the kit may need: the contact pose of every stick attitude the primitives
// choose among on the stick's drums (MotionPrimitives::candidateContacts). They do not depend on the
// acceleration limits (the chosen primitives do), so the limits derived over them are a fixed point of
// make_joint_limits and make_primitives. The start poses lie 2 to 7 cm above a contact and the ways
// between drums between the drums' poses; the margin covers the little more inertia they may have.
std::vector<KDL::JntArray> kitConfigurations(const DrummerModel& model, const std::string& side);

// drum_description's config/joint_limits.yaml (MoveIt's layout, read back by readAccelerationLimitsFile)
// for both arms and head_pan, derived from the URDF's inertias and effort limits over the kit's
// configurations, each joint's line commented with its effort and inertia.
// The one writer of that file: `rosrun drum_motion make_joint_limits`, and the test that it is up to date.
std::string jointLimitsYaml(const DrummerModel& model, const std::string& urdf_xml,
                            const AccelerationDerivation& options = {});

}  // namespace drum_motion
