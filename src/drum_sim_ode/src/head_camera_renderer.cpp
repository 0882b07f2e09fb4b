#include "drum_sim_ode/head_camera_renderer.h"

#include <GL/osmesa.h>
#include <GL/gl.h>

#include <cmath>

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

void colour(const std::array<float, 4>& c) { glColor4f(c[0], c[1], c[2], c[3]); }

void drawBox(double sx, double sy, double sz)
{
  const double x = sx / 2, y = sy / 2, z = sz / 2;
  glBegin(GL_QUADS);
  glNormal3d(1, 0, 0);  glVertex3d(x, -y, -z); glVertex3d(x, y, -z); glVertex3d(x, y, z); glVertex3d(x, -y, z);
  glNormal3d(-1, 0, 0); glVertex3d(-x, -y, -z); glVertex3d(-x, -y, z); glVertex3d(-x, y, z); glVertex3d(-x, y, -z);
  glNormal3d(0, 1, 0);  glVertex3d(-x, y, -z); glVertex3d(-x, y, z); glVertex3d(x, y, z); glVertex3d(x, y, -z);
  glNormal3d(0, -1, 0); glVertex3d(-x, -y, -z); glVertex3d(x, -y, -z); glVertex3d(x, -y, z); glVertex3d(-x, -y, z);
  glNormal3d(0, 0, 1);  glVertex3d(-x, -y, z); glVertex3d(x, -y, z); glVertex3d(x, y, z); glVertex3d(-x, y, z);
  glNormal3d(0, 0, -1); glVertex3d(-x, -y, -z); glVertex3d(-x, y, -z); glVertex3d(x, y, -z); glVertex3d(x, -y, -z);
  glEnd();
}

// A cylinder along z from z0 to z1; the top cap may have its own colour.
void drawCylinder(double r, double z0, double z1, int sides, const std::array<float, 4>& side_colour,
                  const std::array<float, 4>& top_colour)
{
  colour(side_colour);
  glBegin(GL_QUAD_STRIP);
  for (int i = 0; i <= sides; ++i)
  {
    const double a = 2 * M_PI * i / sides;
    glNormal3d(std::cos(a), std::sin(a), 0);
    glVertex3d(r * std::cos(a), r * std::sin(a), z1);
    glVertex3d(r * std::cos(a), r * std::sin(a), z0);
  }
  glEnd();
  glBegin(GL_TRIANGLE_FAN);
  glNormal3d(0, 0, -1);
  glVertex3d(0, 0, z0);
  for (int i = sides; i >= 0; --i)
  {
    const double a = 2 * M_PI * i / sides;
    glVertex3d(r * std::cos(a), r * std::sin(a), z0);
  }
  glEnd();
  colour(top_colour);
  glBegin(GL_TRIANGLE_FAN);
  glNormal3d(0, 0, 1);
  glVertex3d(0, 0, z1);
  for (int i = 0; i <= sides; ++i)
  {
    const double a = 2 * M_PI * i / sides;
    glVertex3d(r * std::cos(a), r * std::sin(a), z1);
  }
  glEnd();
}

void drawSphere(double r, int sides)
{
  const int rings = std::max(3, sides / 2);
  for (int i = 0; i < rings; ++i)
  {
    const double t0 = M_PI * i / rings - M_PI / 2, t1 = M_PI * (i + 1) / rings - M_PI / 2;
    glBegin(GL_QUAD_STRIP);
    for (int k = 0; k <= sides; ++k)
    {
      const double a = 2 * M_PI * k / sides;
      for (double t : { t1, t0 })
      {
        const double nx = std::cos(t) * std::cos(a), ny = std::cos(t) * std::sin(a), nz = std::sin(t);
        glNormal3d(nx, ny, nz);
        glVertex3d(r * nx, r * ny, r * nz);
      }
    }
    glEnd();
  }
}

void drawShape(const VisualShape& s, int sides)
{
  glPushMatrix();
  multiply(s.origin);
  switch (s.type)
  {
    case VisualShape::Type::Box:
      colour(s.rgba);
      drawBox(s.size[0], s.size[1], s.size[2]);
      break;
    case VisualShape::Type::Cylinder:
      drawCylinder(s.size[0], -s.size[1] / 2, s.size[1] / 2, sides, s.rgba, s.rgba);
      break;
    case VisualShape::Type::Sphere:
      colour(s.rgba);
      drawSphere(s.size[0], sides);
      break;
  }
  glPopMatrix();
}

}  // namespace

struct HeadCameraRenderer::Impl
{
  OSMesaContext context = nullptr;
  std::vector<uint8_t> rgba;
  GLuint static_list = 0;
  std::vector<GLuint> body_lists;  // 0 where a body draws nothing
  std::vector<KDL::Frame> body_poses;
  double projection[16] = {};
};

HeadCameraRenderer::HeadCameraRenderer(const RobotWorld& world, const CameraParams& params)
  : params_(params), impl_(std::make_unique<Impl>())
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

  const int sides = std::max(6, params_.cylinder_sides);
  // Everything fixed to the base, the drums and the floor in one list.
  impl_->static_list = glGenLists(1);
  glNewList(impl_->static_list, GL_COMPILE);
  {
    const float fc[] = { static_cast<float>(params_.floor_colour[0]), static_cast<float>(params_.floor_colour[1]),
                         static_cast<float>(params_.floor_colour[2]) };
    glColor3fv(fc);
    glBegin(GL_QUADS);
    glNormal3d(0, 0, 1);
    const double s = 4.0, z = params_.floor_height;
    glVertex3d(-s, -s, z);
    glVertex3d(s, -s, z);
    glVertex3d(s, s, z);
    glVertex3d(-s, s, z);
    glEnd();
  }
  for (const LinkInfo& link : world.links())
    if (link.body < 0)
      for (const VisualShape& s : link.visuals)
      {
        glPushMatrix();
        multiply(link.pose);
        drawShape(s, sides);
        glPopMatrix();
      }
  for (const DrumSurface& d : world.drums())
  {
    const std::array<float, 4> top = { static_cast<float>(d.colour[0]), static_cast<float>(d.colour[1]),
                                       static_cast<float>(d.colour[2]), 1.0f };
    const std::array<float, 4> shell = { 0.55f * top[0], 0.55f * top[1], 0.55f * top[2], 1.0f };
    glPushMatrix();
    multiply(d.pose);
    drawCylinder(d.radius, -d.shell_depth, 0.0, 2 * sides, shell, top);
    glPopMatrix();
  }
  glEndList();

  // One list per moving body, in the body's frame.
  impl_->body_lists.assign(world.bodies().size(), 0);
  for (std::size_t b = 0; b < world.bodies().size(); ++b)
  {
    bool any = false;
    for (const LinkInfo& link : world.links())
      any = any || (link.body == static_cast<int>(b) && !link.visuals.empty());
    if (!any)
      continue;
    impl_->body_lists[b] = glGenLists(1);
    glNewList(impl_->body_lists[b], GL_COMPILE);
    for (const LinkInfo& link : world.links())
      if (link.body == static_cast<int>(b))
        for (const VisualShape& s : link.visuals)
        {
          glPushMatrix();
          multiply(link.pose);
          drawShape(s, sides);
          glPopMatrix();
        }
    glEndList();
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
  const std::size_t pixels = static_cast<std::size_t>(params_.width) * params_.height;
  rgb.resize(pixels * 3);
  const uint8_t* src = impl_->rgba.data();
  uint8_t* dst = rgb.data();
  for (std::size_t i = 0; i < pixels; ++i, src += 4, dst += 3)
  {
    dst[0] = src[0];
    dst[1] = src[1];
    dst[2] = src[2];
  }
}

}  // namespace drum_sim_ode
