#include "drum_sim_ode/robot_world.h"

#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <mutex>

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

KDL::Frame toFrame(const urdf::Pose& p)
{
  double x, y, z, w;
  p.rotation.getQuaternion(x, y, z, w);
  return KDL::Frame(KDL::Rotation::Quaternion(x, y, z, w), KDL::Vector(p.position.x, p.position.y, p.position.z));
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

// Inertia tensor as a KDL rotation-like 3x3 (row-major array).
using Matrix3 = std::array<double, 9>;

Matrix3 rotateInertia(const KDL::Rotation& r, const Matrix3& i)
{
  // R I R^T
  Matrix3 tmp{}, out{};
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      for (int k = 0; k < 3; ++k)
        tmp[a * 3 + b] += r(a, k) * i[k * 3 + b];
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      for (int k = 0; k < 3; ++k)
        out[a * 3 + b] += tmp[a * 3 + k] * r(b, k);
  return out;
}

std::array<float, 4> materialColour(const urdf::ModelInterface& model, const urdf::VisualSharedPtr& visual)
{
  // A visual may name a material defined at the top of the URDF, or carry its own colour.
  urdf::MaterialSharedPtr material = visual->material_name.empty() ? nullptr : model.getMaterial(visual->material_name);
  if (!material)
    material = visual->material;
  if (!material)
    return { 0.6f, 0.6f, 0.6f, 1.0f };
  return { material->color.r, material->color.g, material->color.b, material->color.a };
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
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(urdf_xml);
  if (!model)
    throw ModelError(source + ": not a valid URDF (urdfdom could not parse it)");
  const urdf::LinkConstSharedPtr root = model->getRoot();
  if (!root)
    throw ModelError(source + ": the URDF has no root link");
  base_link_ = root->name;

  // Movable joints below each link, so that the longest chains (the arms) come first.
  std::map<std::string, int> movable_below;
  std::function<int(const urdf::LinkConstSharedPtr&)> count = [&](const urdf::LinkConstSharedPtr& link) {
    int n = 0;
    for (const urdf::LinkSharedPtr& child : link->child_links)
      n += count(child) + (child->parent_joint->type == urdf::Joint::FIXED ? 0 : 1);
    movable_below[link->name] = n;
    return n;
  };
  count(root);

  // Depth-first from the root: zero-angle poses (base frame), bodies and hinges.
  std::vector<KDL::Frame> zero_pose;  // per link, in the base frame at all angles zero
  std::map<std::string, int> link_index;
  std::vector<int> parent_joint_of_body;
  std::function<void(const urdf::LinkConstSharedPtr&, const KDL::Frame&, int)> visit =
      [&](const urdf::LinkConstSharedPtr& link, const KDL::Frame& pose, int body) {
        LinkInfo info;
        info.name = link->name;
        info.body = body;
        if (link->parent_joint)
        {
          info.parent = link->parent_joint->parent_link_name;
          info.origin = toFrame(link->parent_joint->parent_to_joint_origin_transform);
          if (link->parent_joint->type != urdf::Joint::FIXED)
            info.joint = static_cast<int>(joints_.size()) - 1;  // pushed just before visiting this link
        }
        for (const urdf::VisualSharedPtr& v : link->visual_array)
        {
          if (!v || !v->geometry)
            continue;
          VisualShape shape;
          shape.origin = toFrame(v->origin);
          shape.rgba = materialColour(*model, v);
          switch (v->geometry->type)
          {
            case urdf::Geometry::BOX:
            {
              const auto& b = static_cast<const urdf::Box&>(*v->geometry);
              shape.type = VisualShape::Type::Box;
              shape.size = { b.dim.x, b.dim.y, b.dim.z };
              break;
            }
            case urdf::Geometry::CYLINDER:
            {
              const auto& c = static_cast<const urdf::Cylinder&>(*v->geometry);
              shape.type = VisualShape::Type::Cylinder;
              shape.size = { c.radius, c.length, 0.0 };
              break;
            }
            case urdf::Geometry::SPHERE:
            {
              const auto& s = static_cast<const urdf::Sphere&>(*v->geometry);
              shape.type = VisualShape::Type::Sphere;
              shape.size = { s.radius, 0.0, 0.0 };
              break;
            }
            default:
              continue;  // meshes are not drawn: the drummer is made of primitives
          }
          info.visuals.push_back(shape);
        }
        link_index[link->name] = static_cast<int>(links_.size());
        links_.push_back(info);
        zero_pose.push_back(pose);
        if (body >= 0)
          bodies_[body].links.push_back(link->name);

        std::vector<urdf::LinkSharedPtr> children = link->child_links;
        std::sort(children.begin(), children.end(), [&](const urdf::LinkSharedPtr& a, const urdf::LinkSharedPtr& b) {
          const int na = movable_below[a->name] + (a->parent_joint->type == urdf::Joint::FIXED ? 0 : 1);
          const int nb = movable_below[b->name] + (b->parent_joint->type == urdf::Joint::FIXED ? 0 : 1);
          return na != nb ? na > nb : a->parent_joint->name < b->parent_joint->name;
        });
        for (const urdf::LinkSharedPtr& child : children)
        {
          const urdf::JointSharedPtr& joint = child->parent_joint;
          const KDL::Frame origin = toFrame(joint->parent_to_joint_origin_transform);
          const KDL::Frame child_pose = pose * origin;
          if (joint->type == urdf::Joint::FIXED)
          {
            visit(child, child_pose, body);
            continue;
          }
          if (joint->type != urdf::Joint::REVOLUTE && joint->type != urdf::Joint::CONTINUOUS)
            throw ModelError(source + ": joint '" + joint->name +
                             "' is neither fixed, revolute nor continuous (the simulator has hinges only)");
          JointInfo j;
          j.name = joint->name;
          j.parent_link = link->name;
          j.child_link = child->name;
          j.origin = origin;
          j.axis = KDL::Vector(joint->axis.x, joint->axis.y, joint->axis.z);
          if (j.axis.Norm() < 1e-9)
            throw ModelError(source + ": joint '" + joint->name + "' has a zero axis");
          j.axis.Normalize();
          j.continuous = joint->type == urdf::Joint::CONTINUOUS;
          j.lower = -std::numeric_limits<double>::infinity();
          j.upper = std::numeric_limits<double>::infinity();
          if (joint->limits)
          {
            if (!j.continuous)
            {
              j.lower = joint->limits->lower;
              j.upper = joint->limits->upper;
            }
            j.velocity_limit = joint->limits->velocity;
            j.effort_limit = joint->limits->effort;
          }
          else if (!j.continuous)
            throw ModelError(source + ": revolute joint '" + joint->name + "' has no <limit>");
          if (!j.continuous && !(j.lower <= j.upper))
            throw ModelError(source + ": joint '" + joint->name + "' has lower limit above upper limit");
          j.parent_body = body;
          j.body = static_cast<int>(bodies_.size());
          BodyInfo b;
          b.link = child->name;
          bodies_.push_back(b);
          parent_joint_of_body.push_back(static_cast<int>(joints_.size()));
          joints_.push_back(j);
          visit(child, child_pose, j.body);
        }
      };
  visit(root, KDL::Frame::Identity(), -1);

  // Merged mass properties of each body, in the frame of the link its joint moves.
  for (std::size_t b = 0; b < bodies_.size(); ++b)
  {
    BodyInfo& body = bodies_[b];
    const KDL::Frame ref = zero_pose[link_index[body.link]];
    struct Part
    {
      double m;
      KDL::Vector c;
      Matrix3 inertia;
    };
    std::vector<Part> parts;
    for (const std::string& name : body.links)
    {
      const urdf::LinkConstSharedPtr link = model->getLink(name);
      if (!link->inertial || link->inertial->mass <= 0.0)
        continue;
      const urdf::Inertial& in = *link->inertial;
      const KDL::Frame in_ref = ref.Inverse() * zero_pose[link_index[name]] * toFrame(in.origin);
      const Matrix3 local = { in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz };
      parts.push_back({ in.mass, in_ref.p, rotateInertia(in_ref.M, local) });
    }
    double m = 0.0;
    KDL::Vector c = KDL::Vector::Zero();
    for (const Part& p : parts)
    {
      m += p.m;
      c += p.m * p.c;
    }
    if (m <= 0.0)
      throw ModelError(source + ": link '" + body.link + "' is moved by joint '" +
                       joints_[parent_joint_of_body[b]].name + "' but neither it nor a link fixed to it has mass");
    c = c / m;
    Matrix3 inertia{};
    for (const Part& p : parts)
    {
      const KDL::Vector d = p.c - c;
      const double dd = KDL::dot(d, d);
      for (int i = 0; i < 3; ++i)
        for (int k = 0; k < 3; ++k)
          inertia[i * 3 + k] += p.inertia[i * 3 + k] + p.m * ((i == k ? dd : 0.0) - d[i] * d[k]);
    }
    body.mass = m;
    body.com = c;
    body_inertia_.push_back(inertia);

    dMass mass;
    dMassSetParameters(&mass, m, 0, 0, 0, inertia[0], inertia[4], inertia[8], inertia[1], inertia[2], inertia[5]);
    if (!dMassCheck(&mass))
      throw ModelError(source + ": the merged inertia of link '" + body.link + "' is not physical");
    dBodyID ode_body = dBodyCreate(world_);
    dBodySetMass(ode_body, &mass);
    dBodySetAutoDisableFlag(ode_body, 0);
    setOdePose(ode_body, ref * KDL::Frame(c));
    ode_bodies_.push_back(ode_body);
  }

  // Link poses in their body frames (static links: in the base frame).
  for (std::size_t l = 0; l < links_.size(); ++l)
  {
    LinkInfo& link = links_[l];
    if (link.body < 0)
      link.pose = zero_pose[l];
    else
    {
      const BodyInfo& body = bodies_[link.body];
      const KDL::Frame ref = zero_pose[link_index[body.link]];
      link.pose = KDL::Frame(-body.com) * ref.Inverse() * zero_pose[l];
    }
  }

  // Hinges, attached at all angles zero: that configuration is every hinge's angle 0. Body 1 is the child so
  // that the ODE angle grows as the URDF angle does.
  feedback_.resize(joints_.size());
  for (std::size_t j = 0; j < joints_.size(); ++j)
  {
    const JointInfo& info = joints_[j];
    const KDL::Frame joint_frame = zero_pose[link_index[info.child_link]];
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

  // The bodies each joint carries: its own and all below it.
  downstream_.assign(joints_.size(), {});
  for (std::size_t b = 0; b < bodies_.size(); ++b)
    for (int j = parent_joint_of_body[b];;)
    {
      downstream_[j].push_back(static_cast<int>(b));
      const int parent_body = joints_[j].parent_body;
      if (parent_body < 0)
        break;
      j = parent_joint_of_body[parent_body];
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
    parent_link_index_.push_back(link_index[joints_[j].parent_link]);
  }

  // Groups: every joint on the static base starts one; the rest join their parent's.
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

  // Stick tips: the collision sphere centred on each <stick>_stick_tip link.
  for (const std::string stick : { "left", "right" })
  {
    StickTip tip;
    tip.stick = stick;
    tip.link = stick + "_stick_tip";
    const auto it = link_index.find(tip.link);
    if (it == link_index.end())
      throw ModelError(source + ": the robot has no link '" + tip.link + "'");
    const LinkInfo& tip_link = links_[it->second];
    if (tip_link.body < 0)
      throw ModelError(source + ": link '" + tip.link + "' does not move");
    tip.body = tip_link.body;
    tip.position = tip_link.pose.p;
    for (const std::string& name : bodies_[tip.body].links)
    {
      const urdf::LinkConstSharedPtr link = model->getLink(name);
      for (const urdf::CollisionSharedPtr& c : link->collision_array)
        if (c && c->geometry && c->geometry->type == urdf::Geometry::SPHERE)
        {
          const KDL::Vector centre = links_[link_index[name]].pose * toFrame(c->origin).p;
          if ((centre - tip.position).Norm() < 1e-3)
            tip.radius = static_cast<const urdf::Sphere&>(*c->geometry).radius;
        }
    }
    if (tip.radius <= 0.0)
      throw ModelError(source + ": no collision sphere is centred on link '" + tip.link + "' (the stick tip)");
    dGeomID geom = dCreateSphere(nullptr, tip.radius);
    dGeomSetBody(geom, ode_bodies_[tip.body]);
    dGeomSetOffsetPosition(geom, tip.position.x(), tip.position.y(), tip.position.z());
    tip_geoms_.push_back(geom);
    groups_[body_group_[tip.body]].tips.push_back(static_cast<int>(tips_.size()));
    tips_.push_back(tip);
  }

  // Drums, static, at their kit poses.
  const auto frame = link_index.find(kit.frame());
  if (frame == link_index.end() || links_[frame->second].body >= 0)
    throw ModelError("kit_description: frame '" + kit.frame() + "' is not a link fixed to the robot's base '" +
                     base_link_ + "'");
  const KDL::Frame kit_frame = links_[frame->second].pose;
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

  dWorldSetGravity(world_, 0, 0, params_.gravity);
  dWorldSetERP(world_, params_.erp);
  dWorldSetCFM(world_, params_.cfm);
  dWorldSetQuickStepNumIterations(world_, params_.quick_iterations);
  dWorldSetAutoDisableFlag(world_, 0);
  dWorldSetContactSurfaceLayer(world_, 0.0);

  // Where each hinge sits on the body it moves (to follow it when ODE has moved the body).
  for (std::size_t j = 0; j < joints_.size(); ++j)
  {
    const KDL::Frame joint_frame = zero_pose[link_index[joints_[j].child_link]];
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
