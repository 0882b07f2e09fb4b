#include "drum_sim_ode/robot_world.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <utility>

namespace drum_sim_ode
{
namespace
{

void initOde()
{
  static std::once_flag once;
  std::call_once(once, [] { dInitODE2(0); });
  dAllocateODEDataForThread(dAllocateMaskAll);
}

void setOdePose(dBodyID body, const KDL::Frame& f)
{
  dMatrix3 r;
  for (int i = 0; i < 3; ++i)
  {
    for (int j = 0; j < 3; ++j)
      r[i * 4 + j] = f.M(i, j);
    r[i * 4 + 3] = 0.0;
  }
  dBodySetPosition(body, f.p.x(), f.p.y(), f.p.z());
  dBodySetRotation(body, r);
}

void setOdePose(dGeomID geom, const KDL::Frame& f)
{
  dMatrix3 r;
  for (int i = 0; i < 3; ++i)
  {
    for (int j = 0; j < 3; ++j)
      r[i * 4 + j] = f.M(i, j);
    r[i * 4 + 3] = 0.0;
  }
  dGeomSetPosition(geom, f.p.x(), f.p.y(), f.p.z());
  dGeomSetRotation(geom, r);
}

}  // namespace

RobotWorld::RobotWorld(const std::string& urdf_xml, const drum_description::Kit& kit, const WorldParams& params,
                       const std::string& source)
  : params_(params)
{
  if (params_.solver != "dantzig" && params_.solver != "quick")
    throw ModelError("solver must be 'dantzig' or 'quick', got '" + params_.solver + "'");
  if (!(params_.surface_thickness > 0.0))
    throw ModelError("surface_thickness must be positive");
  initOde();
  world_ = dWorldCreate();
  contact_group_ = dJointGroupCreate(0);
  try
  {
    build(urdf_xml, kit, source);
  }
  catch (...)
  {
    for (dGeomID g : tip_geoms_)
      dGeomDestroy(g);
    for (dGeomID g : drum_geoms_)
      dGeomDestroy(g);
    dJointGroupDestroy(contact_group_);
    dWorldDestroy(world_);
    throw;
  }
}

RobotWorld::~RobotWorld()
{
  for (dGeomID g : tip_geoms_)
    dGeomDestroy(g);
  for (dGeomID g : drum_geoms_)
    dGeomDestroy(g);
  dJointGroupDestroy(contact_group_);
  dWorldDestroy(world_);  // also destroys the bodies and hinges
}

void RobotWorld::build(const std::string& urdf_xml, const drum_description::Kit& kit, const std::string& source)
{
  BodyTree tree = buildBodyTree(urdf_xml, source);
  // The stages below read only the tree's poses, link indices and body parents: the rest moves into the world.
  base_link_ = std::move(tree.base_link);
  links_ = std::move(tree.links);
  bodies_ = std::move(tree.bodies);
  joints_ = std::move(tree.joints);
  body_inertia_ = std::move(tree.body_inertia);
  tips_ = std::move(tree.tips);
  createBodies(tree, source);
  createHinges(tree);
  indexChains(tree);
  formGroups();
  createTipGeoms();
  placeDrums(kit);
  configureWorld();
  initState(tree);
}

void RobotWorld::createBodies(const BodyTree& tree, const std::string& source)
{
  for (std::size_t b = 0; b < bodies_.size(); ++b)
  {
    const BodyInfo& body = bodies_[b];
    const std::array<double, 9>& inertia = body_inertia_[b];
    dMass mass;
    dMassSetParameters(&mass, body.mass, 0, 0, 0, inertia[0], inertia[4], inertia[8], inertia[1], inertia[2],
                       inertia[5]);
    if (!dMassCheck(&mass))
      throw ModelError(source + ": the merged inertia of link '" + body.link + "' is not physical");
    dBodyID ode_body = dBodyCreate(world_);
    dBodySetMass(ode_body, &mass);
    dBodySetAutoDisableFlag(ode_body, 0);
    setOdePose(ode_body, tree.zero_pose[tree.link_index.at(body.link)] * KDL::Frame(body.com));
    ode_bodies_.push_back(ode_body);
  }
}

// Hinges, attached at all angles zero: that configuration is every hinge's angle 0. Body 1 is the child so that
// the ODE angle grows as the URDF angle does.
void RobotWorld::createHinges(const BodyTree& tree)
{
  feedback_.resize(joints_.size());
  for (std::size_t j = 0; j < joints_.size(); ++j)
  {
    const JointInfo& info = joints_[j];
    const KDL::Frame joint_frame = tree.zero_pose[tree.link_index.at(info.child_link)];
    const KDL::Vector axis = joint_frame.M * info.axis;
    dJointID hinge = dJointCreateHinge(world_, nullptr);
    dJointAttach(hinge, ode_bodies_[info.body], info.parent_body >= 0 ? ode_bodies_[info.parent_body] : nullptr);
    dJointSetHingeAnchor(hinge, joint_frame.p.x(), joint_frame.p.y(), joint_frame.p.z());
    dJointSetHingeAxis(hinge, axis.x(), axis.y(), axis.z());
    if (!info.continuous)
    {
      dJointSetHingeParam(hinge, dParamLoStop, info.lower);
      dJointSetHingeParam(hinge, dParamHiStop, info.upper);
    }
    dJointSetHingeParam(hinge, dParamFMax, 0.0);
    dJointSetFeedback(hinge, &feedback_[j]);
    hinges_.push_back(hinge);
  }
}

// The bodies each joint carries (its own and all below it), the joints that move each body, the joints that
// hang from each body and each joint's parent link.
void RobotWorld::indexChains(const BodyTree& tree)
{
  downstream_.assign(joints_.size(), {});
  for (std::size_t b = 0; b < bodies_.size(); ++b)
    for (int j = tree.parent_joint_of_body[b];;)
    {
      downstream_[j].push_back(static_cast<int>(b));
      const int parent_body = joints_[j].parent_body;
      if (parent_body < 0)
        break;
      j = tree.parent_joint_of_body[parent_body];
    }

  upstream_.assign(bodies_.size(), {});
  for (std::size_t j = 0; j < joints_.size(); ++j)
    for (int b : downstream_[j])
      upstream_[b].push_back(static_cast<int>(j));  // joints come parent first, so base first
  child_joints_.assign(bodies_.size(), {});
  for (std::size_t j = 0; j < joints_.size(); ++j)
  {
    if (joints_[j].parent_body >= 0)
      child_joints_[joints_[j].parent_body].push_back(static_cast<int>(j));
    parent_link_index_.push_back(tree.link_index.at(joints_[j].parent_link));
  }
}

// Groups: every joint on the static base starts one; the rest join their parent's.
void RobotWorld::formGroups()
{
  joint_group_.assign(joints_.size(), -1);
  body_group_.assign(bodies_.size(), -1);
  for (std::size_t j = 0; j < joints_.size(); ++j)
  {
    const int parent = joints_[j].parent_body;
    int g;
    if (parent < 0)
    {
      g = static_cast<int>(groups_.size());
      groups_.push_back({});
    }
    else
      g = body_group_[parent];
    joint_group_[j] = g;
    body_group_[joints_[j].body] = g;
    groups_[g].joints.push_back(static_cast<int>(j));
    groups_[g].bodies.push_back(joints_[j].body);
  }
}

// Stick tips: a collision sphere on each tip's body.
void RobotWorld::createTipGeoms()
{
  for (std::size_t t = 0; t < tips_.size(); ++t)
  {
    const StickTip& tip = tips_[t];
    dGeomID geom = dCreateSphere(nullptr, tip.radius);
    dGeomSetBody(geom, ode_bodies_[tip.body]);
    dGeomSetOffsetPosition(geom, tip.position.x(), tip.position.y(), tip.position.z());
    tip_geoms_.push_back(geom);
    groups_[body_group_[tip.body]].tips.push_back(static_cast<int>(t));
  }
}

// Drums, static, at their kit poses.
void RobotWorld::placeDrums(const drum_description::Kit& kit)
{
  const int frame = linkIndex(kit.frame());
  if (frame < 0 || links_[frame].body >= 0)
    throw ModelError("kit_description: frame '" + kit.frame() + "' is not a link fixed to the robot's base '" +
                     base_link_ + "'");
  const KDL::Frame kit_frame = links_[frame].pose;
  for (const drum_description::Drum& d : kit.drums())
  {
    DrumSurface drum;
    drum.code = d.code;
    drum.pose = kit_frame * KDL::Frame(KDL::Rotation::RPY(d.rpy[0], d.rpy[1], d.rpy[2]),
                                       KDL::Vector(d.position[0], d.position[1], d.position[2]));
    drum.radius = d.radius;
    drum.restitution = d.restitution;
    drum.colour = d.colour;
    drum.shell_depth = d.shell_depth;
    dGeomID geom = dCreateCylinder(nullptr, d.radius, params_.surface_thickness);
    setOdePose(geom, drum.pose * KDL::Frame(KDL::Vector(0, 0, -0.5 * params_.surface_thickness)));
    drum_geoms_.push_back(geom);
    drums_.push_back(drum);
  }
}

void RobotWorld::configureWorld()
{
  dWorldSetGravity(world_, 0, 0, params_.gravity);
  dWorldSetERP(world_, params_.erp);
  dWorldSetCFM(world_, params_.cfm);
  dWorldSetQuickStepNumIterations(world_, params_.quick_iterations);
  dWorldSetAutoDisableFlag(world_, 0);
  dWorldSetContactSurfaceLayer(world_, 0.0);
}

// Where each hinge sits on the body it moves (to follow it when ODE has moved the body), and the state at every
// angle zero.
void RobotWorld::initState(const BodyTree& tree)
{
  for (std::size_t j = 0; j < joints_.size(); ++j)
  {
    const KDL::Frame joint_frame = tree.zero_pose[tree.link_index.at(joints_[j].child_link)];
    const KDL::Frame body = joint_frame * KDL::Frame(bodies_[joints_[j].body].com);
    anchor_in_body_.push_back(body.Inverse(joint_frame.p));
    axis_in_body_.push_back(body.M.Inverse(joint_frame.M * joints_[j].axis));
  }
  pose_.assign(bodies_.size(), KDL::Frame::Identity());
  linear_velocity_.assign(bodies_.size(), KDL::Vector::Zero());
  angular_velocity_.assign(bodies_.size(), KDL::Vector::Zero());
  axis_.assign(joints_.size(), KDL::Vector::Zero());
  anchor_.assign(joints_.size(), KDL::Vector::Zero());
  q_.assign(joints_.size(), 0.0);
  qd_.assign(joints_.size(), 0.0);
  pending_torque_.assign(joints_.size(), 0.0);
  ode_stale_.assign(groups_.size(), 1);
  setPositions(std::vector<double>(joints_.size(), 0.0));
}

int RobotWorld::jointIndex(const std::string& name) const
{
  for (std::size_t j = 0; j < joints_.size(); ++j)
    if (joints_[j].name == name)
      return static_cast<int>(j);
  return -1;
}

int RobotWorld::linkIndex(const std::string& name) const
{
  for (std::size_t l = 0; l < links_.size(); ++l)
    if (links_[l].name == name)
      return static_cast<int>(l);
  return -1;
}

KDL::Frame RobotWorld::jointTransform(int joint, double q) const
{
  const JointInfo& j = joints_[joint];
  return j.origin * KDL::Frame(KDL::Rotation::Rot2(j.axis, q));
}

void RobotWorld::setPositions(const std::vector<double>& q)
{
  setState(q, std::vector<double>(q.size(), 0.0));
  for (dJointFeedback& f : feedback_)
    f = dJointFeedback{};
  std::fill(pending_torque_.begin(), pending_torque_.end(), 0.0);
  dJointGroupEmpty(contact_group_);
}

void RobotWorld::setState(const std::vector<double>& q, const std::vector<double>& qd, const std::vector<char>* only)
{
  if (q.size() != joints_.size() || qd.size() != joints_.size())
    throw ModelError("setState: " + std::to_string(q.size()) + " angles for " + std::to_string(joints_.size()) +
                     " joints");
  // Joints come parent before child, so each parent body is placed before its children.
  for (std::size_t j = 0; j < joints_.size(); ++j)
  {
    if (only && !(*only)[joint_group_[j]])
      continue;
    const JointInfo& info = joints_[j];
    const LinkInfo& parent = links_[parent_link_index_[j]];
    const KDL::Frame parent_pose = parent.body < 0 ? parent.pose : pose_[parent.body] * parent.pose;
    const KDL::Frame joint_frame = parent_pose * info.origin;
    axis_[j] = joint_frame.M * info.axis;
    anchor_[j] = joint_frame.p;
    pose_[info.body] =
        joint_frame * KDL::Frame(KDL::Rotation::Rot2(info.axis, q[j])) * KDL::Frame(bodies_[info.body].com);
    q_[j] = q[j];
    qd_[j] = qd[j];
  }
  for (std::size_t b = 0; b < bodies_.size(); ++b)
  {
    if (only && !(*only)[body_group_[b]])
      continue;
    KDL::Vector w = KDL::Vector::Zero(), v = KDL::Vector::Zero();
    for (int j : upstream_[b])
    {
      w += qd[j] * axis_[j];
      v += qd[j] * (axis_[j] * (pose_[b].p - anchor_[j]));
    }
    angular_velocity_[b] = w;
    linear_velocity_[b] = v;
  }
  for (std::size_t g = 0; g < groups_.size(); ++g)
    if (!only || (*only)[g])
      ode_stale_[g] = 1;
}

void RobotWorld::syncToOde(int group)
{
  for (int b : groups_[group].bodies)
  {
    setOdePose(ode_bodies_[b], pose_[b]);
    dBodySetLinearVel(ode_bodies_[b], linear_velocity_[b].x(), linear_velocity_[b].y(), linear_velocity_[b].z());
    dBodySetAngularVel(ode_bodies_[b], angular_velocity_[b].x(), angular_velocity_[b].y(), angular_velocity_[b].z());
    dBodySetForce(ode_bodies_[b], 0, 0, 0);
    dBodySetTorque(ode_bodies_[b], 0, 0, 0);
  }
  ode_stale_[group] = 0;
}

void RobotWorld::syncFromOde(int group)
{
  for (int b : groups_[group].bodies)
  {
    const dReal* p = dBodyGetPosition(ode_bodies_[b]);
    const dReal* r = dBodyGetRotation(ode_bodies_[b]);
    const dReal* v = dBodyGetLinearVel(ode_bodies_[b]);
    const dReal* w = dBodyGetAngularVel(ode_bodies_[b]);
    pose_[b] =
        KDL::Frame(KDL::Rotation(r[0], r[1], r[2], r[4], r[5], r[6], r[8], r[9], r[10]), KDL::Vector(p[0], p[1], p[2]));
    linear_velocity_[b] = KDL::Vector(v[0], v[1], v[2]);
    angular_velocity_[b] = KDL::Vector(w[0], w[1], w[2]);
  }
  for (int j : groups_[group].joints)
  {
    const KDL::Frame& child = pose_[joints_[j].body];
    anchor_[j] = child * anchor_in_body_[j];
    axis_[j] = child.M * axis_in_body_[j];
    q_[j] = dJointGetHingeAngle(hinges_[j]);
    qd_[j] = dJointGetHingeAngleRate(hinges_[j]);
  }
}

void RobotWorld::readJoints(double* q, double* qd) const
{
  std::copy(q_.begin(), q_.end(), q);
  std::copy(qd_.begin(), qd_.end(), qd);
}

double RobotWorld::constraintTorque(int joint) const
{
  // Feedback gives the force and the torque about the body's centre of mass; the hinge's point force acts at
  // the anchor, so the torque about the anchor leaves the pure torques of the motor and the limit.
  const dJointFeedback& f = feedback_[joint];
  const KDL::Vector r = pose_[joints_[joint].body].p - anchor_[joint];
  const KDL::Vector torque = KDL::Vector(f.t1[0], f.t1[1], f.t1[2]) + r * KDL::Vector(f.f1[0], f.f1[1], f.f1[2]);
  return KDL::dot(torque, axis_[joint]);
}

void RobotWorld::gravityTorques(double* tau) const
{
  for (std::size_t j = 0; j < joints_.size(); ++j)
  {
    KDL::Vector moment = KDL::Vector::Zero();
    for (int b : downstream_[j])
      moment += (pose_[b].p - anchor_[j]) * KDL::Vector(0, 0, bodies_[b].mass * params_.gravity);
    tau[j] = KDL::dot(moment, axis_[j]);
  }
}

void RobotWorld::setMotor(int joint, double velocity, double max_torque)
{
  dJointSetHingeParam(hinges_[joint], dParamVel, velocity);
  dJointSetHingeParam(hinges_[joint], dParamFMax, max_torque);
}

void RobotWorld::addTorque(int joint, double torque)
{
  pending_torque_[joint] += torque;
}

bool RobotWorld::contactPossible(int group) const
{
  for (std::size_t t = 0; t < tips_.size(); ++t)
  {
    if (group >= 0 && body_group_[tips_[t].body] != group)
      continue;
    const KDL::Vector tip = tipPosition(static_cast<int>(t));
    const double r = tips_[t].radius;
    for (const DrumSurface& d : drums_)
    {
      const KDL::Vector local = d.pose.Inverse(tip);
      if (local.z() <= r && local.z() >= -params_.surface_thickness - r &&
          local.x() * local.x() + local.y() * local.y() <= (d.radius + r) * (d.radius + r))
        return true;
    }
  }
  return false;
}

void RobotWorld::inverseDynamics(const double* qd, const double* qdd, double* tau) const
{
  // World-frame recursive Newton-Euler. The base accelerates upwards at g, which puts gravity on every body.
  const std::size_t nb = bodies_.size(), nj = joints_.size();
  Dynamics& d = dynamics_;
  d.w.resize(nb);
  d.alpha.resize(nb);
  d.acc.resize(nb);
  d.f.resize(nj);
  d.n.resize(nj);
  const KDL::Vector base_acc(0, 0, -params_.gravity);
  for (std::size_t j = 0; j < nj; ++j)
  {
    const int p = joints_[j].parent_body, b = joints_[j].body;
    const KDL::Vector& u = axis_[j];
    const KDL::Vector wp = p >= 0 ? d.w[p] : KDL::Vector::Zero();
    const KDL::Vector ap = p >= 0 ? d.alpha[p] : KDL::Vector::Zero();
    // Acceleration of the anchor as a point of the parent body.
    KDL::Vector a_anchor = base_acc;
    if (p >= 0)
    {
      const KDL::Vector r = anchor_[j] - pose_[p].p;
      a_anchor = d.acc[p] + ap * r + wp * (wp * r);
    }
    d.w[b] = wp + qd[j] * u;
    d.alpha[b] = ap + qdd[j] * u + wp * (qd[j] * u);
    const KDL::Vector r = pose_[b].p - anchor_[j];
    d.acc[b] = a_anchor + d.alpha[b] * r + d.w[b] * (d.w[b] * r);
  }
  for (std::size_t jj = nj; jj-- > 0;)
  {
    const int b = joints_[jj].body;
    const std::array<double, 9>& I = body_inertia_[b];
    const KDL::Rotation& R = pose_[b].M;
    // Inertia in the world frame applied to a vector: R I R^T v.
    auto inertiaTimes = [&](const KDL::Vector& v) {
      const KDL::Vector local = R.Inverse(v);
      return R * KDL::Vector(I[0] * local.x() + I[1] * local.y() + I[2] * local.z(),
                             I[3] * local.x() + I[4] * local.y() + I[5] * local.z(),
                             I[6] * local.x() + I[7] * local.y() + I[8] * local.z());
    };
    const KDL::Vector force = bodies_[b].mass * d.acc[b];
    KDL::Vector moment = inertiaTimes(d.alpha[b]) + d.w[b] * inertiaTimes(d.w[b]) + (pose_[b].p - anchor_[jj]) * force;
    KDL::Vector total = force;
    for (int k : child_joints_[b])
    {
      total += d.f[k];
      moment += d.n[k] + (anchor_[k] - anchor_[jj]) * d.f[k];
    }
    d.f[jj] = total;
    d.n[jj] = moment;
    tau[jj] = KDL::dot(axis_[jj], moment);
  }
}

void RobotWorld::step(double dt, const std::vector<char>* solve)
{
  auto solved = [&](int group) { return !solve || (*solve)[group]; };
  // Bring ODE's bodies up to date where the fast path moved them; leave the other islands out of the step.
  for (std::size_t g = 0; g < groups_.size(); ++g)
  {
    if (solved(static_cast<int>(g)) && ode_stale_[g])
      syncToOde(static_cast<int>(g));
    for (int b : groups_[g].bodies)
    {
      if (solved(static_cast<int>(g)))
        dBodyEnable(ode_bodies_[b]);
      else
        dBodyDisable(ode_bodies_[b]);
    }
  }
  for (std::size_t j = 0; j < joints_.size(); ++j)
  {
    if (pending_torque_[j] != 0.0 && solved(joint_group_[j]))
      dJointAddHingeTorque(hinges_[j], pending_torque_[j]);
    pending_torque_[j] = 0.0;
  }
  contacts_last_step_ = 0;
  dContactGeom contacts[4];
  for (std::size_t t = 0; t < tips_.size(); ++t)
  {
    if (!solved(body_group_[tips_[t].body]))
      continue;
    const KDL::Vector tip = tipPosition(static_cast<int>(t));
    const double r = tips_[t].radius;
    for (std::size_t d = 0; d < drums_.size(); ++d)
    {
      // Cheap rejection first: most steps no tip is near any surface.
      const KDL::Vector local = drums_[d].pose.Inverse(tip);
      if (local.z() > r || local.z() < -params_.surface_thickness - r ||
          local.x() * local.x() + local.y() * local.y() > (drums_[d].radius + r) * (drums_[d].radius + r))
        continue;
      const int n = dCollide(tip_geoms_[t], drum_geoms_[d], 4, contacts, sizeof(dContactGeom));
      for (int i = 0; i < n; ++i)
      {
        dContact contact{};
        contact.surface.mode = dContactBounce | dContactApprox1;
        contact.surface.mu = params_.contact_friction;
        contact.surface.bounce = drums_[d].restitution;
        contact.surface.bounce_vel = params_.contact_bounce_velocity;
        contact.geom = contacts[i];
        dJointID joint = dJointCreateContact(world_, contact_group_, &contact);
        dJointAttach(joint, ode_bodies_[tips_[t].body], nullptr);
        ++contacts_last_step_;
      }
    }
  }
  if (params_.solver == "quick")
    dWorldQuickStep(world_, dt);
  else
    dWorldStep(world_, dt);
  dJointGroupEmpty(contact_group_);
  for (std::size_t g = 0; g < groups_.size(); ++g)
    if (solved(static_cast<int>(g)))
      syncFromOde(static_cast<int>(g));
}

KDL::Frame RobotWorld::bodyPose(int body) const
{
  return pose_[body];
}

KDL::Frame RobotWorld::linkPose(int link) const
{
  const LinkInfo& l = links_[link];
  return l.body < 0 ? l.pose : pose_[l.body] * l.pose;
}

KDL::Vector RobotWorld::tipPosition(int tip) const
{
  return pose_[tips_[tip].body] * tips_[tip].position;
}

}  // namespace drum_sim_ode
