// The ODE world of the drummer and its kit, built from the URDF and the kit description. ROS-free.
//
// Every revolute (or continuous) joint becomes an ODE hinge with its URDF limits. A link fixed to its parent is
// merged into its parent's body (masses and inertias added with the parallel-axis theorem), so one ODE body
// stands for each moving group of links and links fixed to the base are the static environment. Each body's
// frame has the orientation of the link its joint moves and its origin at the merged centre of mass (as ODE
// requires). The drums are static: each playing surface is a thin ODE cylinder whose top face is the
// surface, at its kit pose. Only the stick tips (the collision spheres at `left_stick_tip` and
// `right_stick_tip`) collide, and only with the playing surfaces: that is all drumming needs.
#pragma once

#include "drum_sim_ode/body_tree.h"

#include <drum_description/kit.h>
#include <ode/ode.h>
#include <kdl/frames.hpp>

#include <array>
#include <stdexcept>
#include <string>
#include <vector>

namespace drum_sim_ode
{

struct WorldParams
{
  double gravity = -9.81;                 // m/s^2 along the base z axis
  double erp = 0.2;                       // share of a joint's position error corrected per step
  double cfm = 1e-9;                      // constraint force mixing: softness of every constraint
  std::string solver = "dantzig";         // dantzig: dWorldStep (exact LCP) | quick: dWorldQuickStep
  int quick_iterations = 50;              // iterations of the quick solver
  double contact_friction = 0.6;          // Coulomb friction between stick tip and drum surface
  double contact_bounce_velocity = 0.05;  // m/s: slower impacts do not bounce
  double surface_thickness = 0.02;        // m: depth of a playing surface's collision cylinder
};

struct DrumSurface
{
  std::string code;
  KDL::Frame pose;  // the drum frame in the base frame: origin at the surface centre, z the surface normal
  double radius = 0.0;
  double restitution = 0.0;
  std::array<double, 3> colour{};
  double shell_depth = 0.0;
};

class RobotWorld
{
public:
  // `source` names the URDF in error messages.
  RobotWorld(const std::string& urdf_xml, const drum_description::Kit& kit, const WorldParams& params,
             const std::string& source = "robot_description");
  ~RobotWorld();
  RobotWorld(const RobotWorld&) = delete;
  RobotWorld& operator=(const RobotWorld&) = delete;

  const std::string& baseLink() const { return base_link_; }
  // Revolute joints, the longest chains first: left arm, right arm, head.
  const std::vector<JointInfo>& joints() const { return joints_; }
  int jointIndex(const std::string& name) const;  // -1 when unknown
  const std::vector<BodyInfo>& bodies() const { return bodies_; }
  const std::vector<LinkInfo>& links() const { return links_; }
  int linkIndex(const std::string& name) const;  // -1 when unknown
  const std::vector<StickTip>& tips() const { return tips_; }
  const std::vector<DrumSurface>& drums() const { return drums_; }
  const WorldParams& params() const { return params_; }

  // Puts every body where the joint angles q (one per joints()) place it, at rest, with no contacts.
  void setPositions(const std::vector<double>& q);
  // Joint angles and rates: as set, or as the ODE hinges measured them after a step ODE solved.
  void readJoints(double* q, double* qd) const;
  // The torque the hinge's motor and limit put on its body about the axis during the last step (N m).
  double constraintTorque(int joint) const;
  // The torque gravity puts on every joint about its axis in the current state (N m), one per joints().
  void gravityTorques(double* tau) const;
  // Velocity motor of a joint for the next step: reach `velocity` (rad/s) with at most `max_torque` (N m).
  void setMotor(int joint, double velocity, double max_torque);
  // Adds a torque (N m) between the joint's body and its parent for the next step ODE solves.
  void addTorque(int joint, double torque);
  // The independent parts of the robot: each chain hanging from the static base (left arm, right arm, head),
  // its joints, bodies and stick tips. ODE solves each as its own island.
  struct Group
  {
    std::vector<int> joints;
    std::vector<int> bodies;
    std::vector<int> tips;
  };
  const std::vector<Group>& groups() const { return groups_; }
  int groupOfJoint(int joint) const { return joint_group_[joint]; }

  // One physics step of dt seconds: contacts of the stick tips with the playing surfaces, then the solver.
  // With `solve` (one flag per group) only those groups are stepped; the others are left where they are.
  void step(double dt, const std::vector<char>* solve = nullptr);
  // Whether a stick tip of `group` (-1: any) is close enough to a playing surface for step() to make a contact.
  bool contactPossible(int group = -1) const;
  // Joint torques (N m, about each axis) that give joint accelerations qdd at joint rates qd in the current
  // pose, gravity included: recursive Newton-Euler over the bodies (the merged URDF inertias).
  void inverseDynamics(const double* qd, const double* qdd, double* tau) const;
  // Puts every body (of the groups flagged in `only`, when given) where angles q place it, moving as joint
  // rates qd make it move; clears the forces applied to them.
  void setState(const std::vector<double>& q, const std::vector<double>& qd, const std::vector<char>* only = nullptr);
  int contactsInLastStep() const { return contacts_last_step_; }

  KDL::Frame bodyPose(int body) const;
  KDL::Frame linkPose(int link) const;
  KDL::Vector tipPosition(int tip) const;
  // Parent link to child link of a joint at angle q (what /tf carries).
  KDL::Frame jointTransform(int joint, double q) const;

private:
  // The stages of the construction, in order: the body tree (body_tree.h), then ODE's bodies, hinges, the
  // kinematic chains and islands, the tips' and drums' geometry, the world's parameters and the state.
  void build(const std::string& urdf_xml, const drum_description::Kit& kit, const std::string& source);
  void createBodies(const BodyTree& tree, const std::string& source);
  void createHinges(const BodyTree& tree);
  void indexChains(const BodyTree& tree);
  void formGroups();
  void createTipGeoms();
  void placeDrums(const drum_description::Kit& kit);
  void configureWorld();
  void initState(const BodyTree& tree);

  WorldParams params_;
  std::string base_link_;
  std::vector<JointInfo> joints_;
  std::vector<BodyInfo> bodies_;
  std::vector<LinkInfo> links_;
  std::vector<StickTip> tips_;
  std::vector<DrumSurface> drums_;
  std::vector<Group> groups_;
  std::vector<int> joint_group_;
  std::vector<int> body_group_;
  std::vector<std::vector<int>> downstream_;         // per joint: the bodies it carries
  std::vector<std::vector<int>> upstream_;           // per body: the joints that move it, base first
  std::vector<std::vector<int>> child_joints_;       // per body: the joints that hang from it
  std::vector<int> parent_link_index_;               // per joint: index of its parent link
  std::vector<std::array<double, 9>> body_inertia_;  // per body: inertia about the COM in the body frame
  struct Dynamics                                    // inverse dynamics work space, kept to spare allocations
  {
    std::vector<KDL::Vector> w, alpha, acc, f, n;
  };
  mutable Dynamics dynamics_;
  void syncToOde(int group);
  void syncFromOde(int group);

  // The state of every body and joint. The fast path (setState) keeps it up to date by kinematics alone; an
  // island's ODE bodies are brought up to date from it only when ODE is to solve that island, and it is read
  // back from them afterwards.
  std::vector<KDL::Frame> pose_;  // per body: its frame (origin at the centre of mass)
  std::vector<KDL::Vector> linear_velocity_, angular_velocity_;
  std::vector<KDL::Vector> axis_, anchor_;  // per joint, in the base frame
  std::vector<double> q_, qd_;
  std::vector<char> ode_stale_;                             // per group: ODE's bodies lag behind the state
  std::vector<double> pending_torque_;                      // per joint, for the next step ODE solves
  std::vector<KDL::Vector> anchor_in_body_, axis_in_body_;  // per joint, in the frame of the body it moves

  dWorldID world_ = nullptr;
  dJointGroupID contact_group_ = nullptr;
  std::vector<dBodyID> ode_bodies_;
  std::vector<dJointID> hinges_;
  std::vector<dJointFeedback> feedback_;
  std::vector<dGeomID> tip_geoms_;
  std::vector<dGeomID> drum_geoms_;
  int contacts_last_step_ = 0;
};

}  // namespace drum_sim_ode
