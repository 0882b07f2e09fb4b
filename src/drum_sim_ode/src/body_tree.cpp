#include "drum_sim_ode/body_tree.h"

#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <functional>
#include <limits>

namespace drum_sim_ode
{
namespace
{

KDL::Frame toFrame(const urdf::Pose& p)
{
  double x, y, z, w;
  p.rotation.getQuaternion(x, y, z, w);
  return KDL::Frame(KDL::Rotation::Quaternion(x, y, z, w), KDL::Vector(p.position.x, p.position.y, p.position.z));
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

BodyTree buildBodyTree(const std::string& urdf_xml, const std::string& source)
{
  BodyTree tree;

  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(urdf_xml);
  if (!model)
    throw ModelError(source + ": not a valid URDF (urdfdom could not parse it)");
  const urdf::LinkConstSharedPtr root = model->getRoot();
  if (!root)
    throw ModelError(source + ": the URDF has no root link");
  tree.base_link = root->name;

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
            info.joint = static_cast<int>(tree.joints.size()) - 1;  // pushed just before visiting this link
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
        tree.link_index[link->name] = static_cast<int>(tree.links.size());
        tree.links.push_back(info);
        tree.zero_pose.push_back(pose);
        if (body >= 0)
          tree.bodies[body].links.push_back(link->name);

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
          j.body = static_cast<int>(tree.bodies.size());
          BodyInfo b;
          b.link = child->name;
          tree.bodies.push_back(b);
          tree.parent_joint_of_body.push_back(static_cast<int>(tree.joints.size()));
          tree.joints.push_back(j);
          visit(child, child_pose, j.body);
        }
      };
  visit(root, KDL::Frame::Identity(), -1);

  // Merged mass properties of each body, in the frame of the link its joint moves.
  for (std::size_t b = 0; b < tree.bodies.size(); ++b)
  {
    BodyInfo& body = tree.bodies[b];
    const KDL::Frame ref = tree.zero_pose[tree.link_index[body.link]];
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
      const KDL::Frame in_ref = ref.Inverse() * tree.zero_pose[tree.link_index[name]] * toFrame(in.origin);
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
                       tree.joints[tree.parent_joint_of_body[b]].name +
                       "' but neither it nor a link fixed to it has mass");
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
    tree.body_inertia.push_back(inertia);
  }

  // Link poses in their body frames (static links: in the base frame).
  for (std::size_t l = 0; l < tree.links.size(); ++l)
  {
    LinkInfo& link = tree.links[l];
    if (link.body < 0)
      link.pose = tree.zero_pose[l];
    else
    {
      const BodyInfo& body = tree.bodies[link.body];
      const KDL::Frame ref = tree.zero_pose[tree.link_index[body.link]];
      link.pose = KDL::Frame(-body.com) * ref.Inverse() * tree.zero_pose[l];
    }
  }

  // Stick tips: the collision sphere centred on each <stick>_stick_tip link.
  for (const std::string stick : { "left", "right" })
  {
    StickTip tip;
    tip.stick = stick;
    tip.link = stick + "_stick_tip";
    const auto it = tree.link_index.find(tip.link);
    if (it == tree.link_index.end())
      throw ModelError(source + ": the robot has no link '" + tip.link + "'");
    const LinkInfo& tip_link = tree.links[it->second];
    if (tip_link.body < 0)
      throw ModelError(source + ": link '" + tip.link + "' does not move");
    tip.body = tip_link.body;
    tip.position = tip_link.pose.p;
    for (const std::string& name : tree.bodies[tip.body].links)
    {
      const urdf::LinkConstSharedPtr link = model->getLink(name);
      for (const urdf::CollisionSharedPtr& c : link->collision_array)
        if (c && c->geometry && c->geometry->type == urdf::Geometry::SPHERE)
        {
          const KDL::Vector centre = tree.links[tree.link_index[name]].pose * toFrame(c->origin).p;
          if ((centre - tip.position).Norm() < 1e-3)
            tip.radius = static_cast<const urdf::Sphere&>(*c->geometry).radius;
        }
    }
    if (tip.radius <= 0.0)
      throw ModelError(source + ": no collision sphere is centred on link '" + tip.link + "' (the stick tip)");
    tree.tips.push_back(tip);
  }

  return tree;
}

}  // namespace drum_sim_ode
