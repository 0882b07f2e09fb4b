#include "drum_sim_ode/head_camera_renderer.h"

#include <GL/gl.h>
#include <GL/osmesa.h>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace drum_sim_ode
{
namespace
{

// Column-major 4x4 of a frame, as glMultMatrixd wants it.
void toGl(const KDL::Frame& f, double m[16])
{
  for (int c = 0; c < 3; ++c)
  {
    for (int r = 0; r < 3; ++r)
      m[c * 4 + r] = f.M(r, c);
    m[c * 4 + 3] = 0.0;
  }
  m[12] = f.p.x();
  m[13] = f.p.y();
  m[14] = f.p.z();
  m[15] = 1.0;
}

void multiply(const KDL::Frame& f)
{
  double m[16];
  toGl(f, m);
  glMultMatrixd(m);
}

// Triangles with a normal and a colour per vertex, in one frame: a body's whole geometry becomes one draw call
// (llvmpipe spends most of a small frame on per-draw overhead, not on pixels).
class Mesh
{
public:
  std::vector<float> data;      // per vertex: x y z nx ny nz r g b
  std::vector<GLuint> indices;  // three per triangle

  std::size_t vertices() const { return data.size() / 9; }

  GLuint vertex(const KDL::Frame& f, const KDL::Vector& p, const KDL::Vector& n, const std::array<float, 4>& c)
  {
    const KDL::Vector v = f * p;
    const KDL::Vector m = f.M * n;
    data.insert(data.end(),
                { static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z()),
                  static_cast<float>(m.x()), static_cast<float>(m.y()), static_cast<float>(m.z()), c[0], c[1], c[2] });
    return static_cast<GLuint>(vertices() - 1);
  }

  void triangle(const KDL::Frame& f, const KDL::Vector (&p)[3], const KDL::Vector (&n)[3],
                const std::array<float, 4>& c)
  {
    for (int i = 0; i < 3; ++i)
      indices.push_back(vertex(f, p[i], n[i], c));
  }

  // Two triangles sharing their diagonal's vertices.
  void quad(const KDL::Frame& f, const KDL::Vector& a, const KDL::Vector& b, const KDL::Vector& c, const KDL::Vector& d,
            const KDL::Vector& na, const KDL::Vector& nb, const KDL::Vector& nc, const KDL::Vector& nd,
            const std::array<float, 4>& col)
  {
    const GLuint ia = vertex(f, a, na, col), ib = vertex(f, b, nb, col), ic = vertex(f, c, nc, col),
                 id = vertex(f, d, nd, col);
    indices.insert(indices.end(), { ia, ib, ic, ia, ic, id });
  }

  void box(const KDL::Frame& f, double sx, double sy, double sz, const std::array<float, 4>& col)
  {
    const double x = sx / 2, y = sy / 2, z = sz / 2;
    for (int axis = 0; axis < 3; ++axis)
      for (int sign : { -1, 1 })
      {
        // The face whose normal is +-axis, counter-clockwise seen from outside.
        KDL::Vector n(0, 0, 0);
        n[axis] = sign;
        const int u = (axis + 1) % 3, v = (axis + 2) % 3;
        const double half[3] = { x, y, z };
        auto corner = [&](double su, double sv) {
          KDL::Vector p(0, 0, 0);
          p[axis] = sign * half[axis];
          p[u] = su * half[u];
          p[v] = sv * half[v];
          return p;
        };
        if (sign > 0)
          quad(f, corner(-1, -1), corner(1, -1), corner(1, 1), corner(-1, 1), n, n, n, n, col);
        else
          quad(f, corner(-1, -1), corner(-1, 1), corner(1, 1), corner(1, -1), n, n, n, n, col);
      }
  }

  // Along z from z0 to z1; the top cap may have its own colour; no bottom cap where none can be seen.
  void cylinder(const KDL::Frame& f, double r, double z0, double z1, int sides, const std::array<float, 4>& side,
                const std::array<float, 4>& top, bool bottom = true)
  {
    const KDL::Vector up(0, 0, 1), down(0, 0, -1);
    for (int i = 0; i < sides; ++i)
    {
      const double a0 = 2 * M_PI * i / sides, a1 = 2 * M_PI * (i + 1) / sides;
      const KDL::Vector n0(std::cos(a0), std::sin(a0), 0), n1(std::cos(a1), std::sin(a1), 0);
      const KDL::Vector b0 = r * n0 + z0 * up, b1 = r * n1 + z0 * up, t0 = r * n0 + z1 * up, t1 = r * n1 + z1 * up;
      quad(f, b0, b1, t1, t0, n0, n1, n1, n0, side);
      triangle(f, { KDL::Vector(0, 0, z1), t0, t1 }, { up, up, up }, top);
      if (bottom)
        triangle(f, { KDL::Vector(0, 0, z0), b1, b0 }, { down, down, down }, side);
    }
  }

  void sphere(const KDL::Frame& f, double r, int sides, const std::array<float, 4>& col)
  {
    const int rings = std::max(3, sides / 2);
    auto point = [&](int ring, int k) {
      const double t = M_PI * ring / rings - M_PI / 2, a = 2 * M_PI * k / sides;
      return KDL::Vector(std::cos(t) * std::cos(a), std::cos(t) * std::sin(a), std::sin(t));
    };
    for (int i = 0; i < rings; ++i)
      for (int k = 0; k < sides; ++k)
      {
        const KDL::Vector a = point(i, k), b = point(i, k + 1), c = point(i + 1, k + 1), d = point(i + 1, k);
        quad(f, r * a, r * b, r * c, r * d, a, b, c, d, col);
      }
  }

  void shape(const KDL::Frame& link, const VisualShape& s, int sides)
  {
    const KDL::Frame f = link * s.origin;
    switch (s.type)
    {
      case VisualShape::Type::Box:
        box(f, s.size[0], s.size[1], s.size[2], s.rgba);
        break;
      case VisualShape::Type::Cylinder:
        cylinder(f, s.size[0], -s.size[1] / 2, s.size[1] / 2, sides, s.rgba, s.rgba);
        break;
      case VisualShape::Type::Sphere:
        sphere(f, s.size[0], std::max(6, sides / 2), s.rgba);
        break;
    }
  }
};

void copyOut(const std::vector<uint8_t>& rgba, std::size_t pixels, std::vector<uint8_t>& rgb)
{
  rgb.resize(pixels * 3);
  const uint8_t* src = rgba.data();
  uint8_t* dst = rgb.data();
  for (std::size_t i = 0; i < pixels; ++i, src += 4, dst += 3)
  {
    dst[0] = src[0];
    dst[1] = src[1];
    dst[2] = src[2];
  }
}

// Compiles a mesh into a display list of a single draw; 0 for an empty mesh.
GLuint compile(const Mesh& mesh)
{
  if (mesh.vertices() == 0)
    return 0;
  const GLuint list = glGenLists(1);
  glEnableClientState(GL_VERTEX_ARRAY);
  glEnableClientState(GL_NORMAL_ARRAY);
  glEnableClientState(GL_COLOR_ARRAY);
  const GLsizei stride = 9 * sizeof(float);
  glVertexPointer(3, GL_FLOAT, stride, mesh.data.data());
  glNormalPointer(GL_FLOAT, stride, mesh.data.data() + 3);
  glColorPointer(3, GL_FLOAT, stride, mesh.data.data() + 6);
  glNewList(list, GL_COMPILE);
  glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(mesh.indices.size()), GL_UNSIGNED_INT, mesh.indices.data());
  glEndList();
  glDisableClientState(GL_VERTEX_ARRAY);
  glDisableClientState(GL_NORMAL_ARRAY);
  glDisableClientState(GL_COLOR_ARRAY);
  return list;
}

}  // namespace

struct HeadCameraRenderer::Impl
{
  OSMesaContext context = nullptr;
  std::vector<uint8_t> rgba;
  GLuint static_list = 0;
  std::vector<GLuint> body_lists;  // 0 where a body draws nothing
  std::vector<KDL::Frame> body_poses;
  // What the last frame showed: an unchanged scene (a robot holding still) is not drawn again.
  std::vector<KDL::Frame> drawn_poses;
  KDL::Frame drawn_camera;
  bool drawn = false;
};

HeadCameraRenderer::HeadCameraRenderer(const RobotWorld& world, const CameraParams& params)
  : params_(params)
  , impl_(std::make_unique<Impl>())
{
  if (params_.width <= 0 || params_.height <= 0 || params_.width > 4096 || params_.height > 4096)
    throw ModelError("camera width and height must lie in 1..4096");
  if (!(params_.horizontal_fov > 0.0 && params_.horizontal_fov < 3.0))
    throw ModelError("camera horizontal_fov must lie between 0 and 3 rad");
  if (!(params_.near_clip > 0.0 && params_.far_clip > params_.near_clip))
    throw ModelError("camera clip distances must satisfy 0 < near < far");
  camera_link_ = world.linkIndex(params_.optical_frame);
  if (camera_link_ < 0)
    throw ModelError("camera frame '" + params_.optical_frame + "' is not a link of the robot");

  impl_->context = OSMesaCreateContextExt(OSMESA_RGBA, 16, 0, 0, nullptr);
  if (!impl_->context)
    throw ModelError("OSMesa could not create an off-screen OpenGL context");
  impl_->rgba.assign(static_cast<std::size_t>(params_.width) * params_.height * 4, 0);
  if (!OSMesaMakeCurrent(impl_->context, impl_->rgba.data(), GL_UNSIGNED_BYTE, params_.width, params_.height))
  {
    OSMesaDestroyContext(impl_->context);
    throw ModelError("OSMesa could not bind the off-screen buffer");
  }
  OSMesaPixelStore(OSMESA_Y_UP, 0);  // row 0 is the top row, as in sensor_msgs/Image

  glViewport(0, 0, params_.width, params_.height);
  glEnable(GL_DEPTH_TEST);
  glEnable(GL_CULL_FACE);
  glCullFace(GL_BACK);
  glShadeModel(GL_SMOOTH);
  glEnable(GL_LIGHTING);
  glEnable(GL_LIGHT0);
  glEnable(GL_COLOR_MATERIAL);
  glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE);
  // Ambient plus diffuse add up to about 1 on a surface facing the light, so an upward drum surface shows
  // its kit colour nearly unchanged.
  const GLfloat ambient[] = { 0.36f, 0.36f, 0.36f, 1.0f };
  const GLfloat diffuse[] = { 0.64f, 0.64f, 0.64f, 1.0f };
  const GLfloat none[] = { 0.0f, 0.0f, 0.0f, 1.0f };
  glLightModelfv(GL_LIGHT_MODEL_AMBIENT, none);
  glLightfv(GL_LIGHT0, GL_AMBIENT, ambient);
  glLightfv(GL_LIGHT0, GL_DIFFUSE, diffuse);
  glLightfv(GL_LIGHT0, GL_SPECULAR, none);
  glClearColor(static_cast<float>(params_.sky_colour[0]), static_cast<float>(params_.sky_colour[1]),
               static_cast<float>(params_.sky_colour[2]), 1.0f);

  const double n = params_.near_clip, f = params_.far_clip;
  const double tx = std::tan(params_.horizontal_fov / 2);
  const double ty = tx * params_.height / params_.width;
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  glFrustum(-n * tx, n * tx, -n * ty, n * ty, n, f);
  glMatrixMode(GL_MODELVIEW);

  // About one cylinder side per 6 pixels of image width is as round as the image can show.
  const int sides =
      params_.cylinder_sides > 0 ? std::max(6, params_.cylinder_sides) : std::clamp(params_.width / 6, 8, 32);
  // Everything fixed to the base, the drums and the floor in one draw.
  Mesh fixed;
  {
    const double s = 4.0, z = params_.floor_height;
    const std::array<float, 4> floor = { static_cast<float>(params_.floor_colour[0]),
                                         static_cast<float>(params_.floor_colour[1]),
                                         static_cast<float>(params_.floor_colour[2]), 1.0f };
    const KDL::Vector up(0, 0, 1);
    fixed.quad(KDL::Frame::Identity(), KDL::Vector(-s, -s, z), KDL::Vector(s, -s, z), KDL::Vector(s, s, z),
               KDL::Vector(-s, s, z), up, up, up, up, floor);
  }
  for (const LinkInfo& link : world.links())
    if (link.body < 0)
      for (const VisualShape& s : link.visuals)
        fixed.shape(link.pose, s, sides);
  for (const DrumSurface& d : world.drums())
  {
    const std::array<float, 4> top = { static_cast<float>(d.colour[0]), static_cast<float>(d.colour[1]),
                                       static_cast<float>(d.colour[2]), 1.0f };
    const std::array<float, 4> shell = { 0.55f * top[0], 0.55f * top[1], 0.55f * top[2], 1.0f };
    fixed.cylinder(d.pose, d.radius, -d.shell_depth, 0.0, sides, shell, top, false);  // seen from above
  }
  impl_->static_list = compile(fixed);

  // One draw per moving body, in the body's frame.
  impl_->body_lists.assign(world.bodies().size(), 0);
  for (std::size_t b = 0; b < world.bodies().size(); ++b)
  {
    Mesh mesh;
    for (const LinkInfo& link : world.links())
      if (link.body == static_cast<int>(b))
        for (const VisualShape& s : link.visuals)
          mesh.shape(link.pose, s, sides);
    impl_->body_lists[b] = compile(mesh);
  }
  impl_->body_poses.resize(world.bodies().size());
}

HeadCameraRenderer::~HeadCameraRenderer()
{
  if (impl_->context)
    OSMesaDestroyContext(impl_->context);
}

CameraIntrinsics HeadCameraRenderer::intrinsics() const
{
  CameraIntrinsics k;
  k.width = params_.width;
  k.height = params_.height;
  k.fx = 0.5 * params_.width / std::tan(params_.horizontal_fov / 2);
  k.fy = k.fx;  // square pixels
  k.cx = 0.5 * params_.width - 0.5;
  k.cy = 0.5 * params_.height - 0.5;
  return k;
}

void HeadCameraRenderer::render(const RobotWorld& world, std::vector<uint8_t>& rgb)
{
  for (std::size_t b = 0; b < impl_->body_poses.size(); ++b)
    impl_->body_poses[b] = world.bodyPose(static_cast<int>(b));
  render(world.linkPose(camera_link_), impl_->body_poses, rgb);
}

void HeadCameraRenderer::render(const KDL::Frame& camera, const std::vector<KDL::Frame>& body_poses,
                                std::vector<uint8_t>& rgb)
{
  const std::size_t pixels = static_cast<std::size_t>(params_.width) * params_.height;
  // Bit for bit the same poses draw bit for bit the same image.
  if (impl_->drawn && body_poses.size() == impl_->drawn_poses.size() &&
      std::memcmp(&camera, &impl_->drawn_camera, sizeof(KDL::Frame)) == 0 &&
      std::memcmp(body_poses.data(), impl_->drawn_poses.data(), body_poses.size() * sizeof(KDL::Frame)) == 0)
  {
    copyOut(impl_->rgba, pixels, rgb);
    return;
  }
  impl_->drawn_poses = body_poses;
  impl_->drawn_camera = camera;
  impl_->drawn = true;
  if (OSMesaGetCurrentContext() != impl_->context)
    OSMesaMakeCurrent(impl_->context, impl_->rgba.data(), GL_UNSIGNED_BYTE, params_.width, params_.height);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  // OpenGL's eye looks along -z with y up; the optical frame looks along +z with y down.
  const KDL::Frame flip(KDL::Rotation(1, 0, 0, 0, -1, 0, 0, 0, -1));
  double view[16];
  toGl(flip * camera.Inverse(), view);
  glLoadMatrixd(view);
  const GLfloat light[] = { 0.25f, 0.15f, 1.0f, 0.0f };  // directional, from above and in front
  glLightfv(GL_LIGHT0, GL_POSITION, light);
  if (impl_->static_list)
    glCallList(impl_->static_list);
  for (std::size_t b = 0; b < impl_->body_lists.size() && b < body_poses.size(); ++b)
    if (impl_->body_lists[b])
    {
      glPushMatrix();
      multiply(body_poses[b]);
      glCallList(impl_->body_lists[b]);
      glPopMatrix();
    }
  glFinish();
  copyOut(impl_->rgba, pixels, rgb);
}

}  // namespace drum_sim_ode
