// The head camera: drums where the intrinsics put them, in their kit colours; sizes; determinism.
#include "drum_sim_ode/head_camera_renderer.h"
#include "drum_sim_ode/simulation.h"

#include "fixtures.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace drum_sim_ode;
using drum_sim_ode_test::description;

namespace
{
std::array<double, 3> pixel(const std::vector<uint8_t>& rgb, int width, int u, int v)
{
  const std::size_t i = (static_cast<std::size_t>(v) * width + u) * 3;
  return { rgb[i] / 255.0, rgb[i + 1] / 255.0, rgb[i + 2] / 255.0 };
}

double distance(const std::array<double, 3>& a, const std::array<double, 3>& b)
{
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}
}  // namespace

TEST(HeadCameraRenderer, EachDrumCentreShowsThatDrumsColour)
{
  const Simulation sim(description().urdf, description().kit, description().ready, {});
  for (const int size : { 64, 120 })
  {
    CameraParams params;
    params.width = params.height = size;
    HeadCameraRenderer camera(sim.world(), params);
    std::vector<uint8_t> rgb;
    camera.render(sim.world(), rgb);
    ASSERT_EQ(rgb.size(), static_cast<std::size_t>(size * size * 3));
    const CameraIntrinsics k = camera.intrinsics();
    const KDL::Frame optical = sim.linkPose("head_camera_optical");
    for (const DrumSurface& drum : sim.world().drums())
    {
      const KDL::Vector c = optical.Inverse(drum.pose.p);  // the centre in the optical frame
      ASSERT_GT(c.z(), 0.0) << drum.code << " is behind the camera";
      const int u = static_cast<int>(std::lround(k.fx * c.x() / c.z() + k.cx));
      const int v = static_cast<int>(std::lround(k.fy * c.y() / c.z() + k.cy));
      ASSERT_TRUE(u >= 0 && u < size && v >= 0 && v < size) << drum.code << " projects outside the image";
      const auto seen = pixel(rgb, size, u, v);
      EXPECT_LT(distance(seen, drum.colour), 0.12) << drum.code << " at pixel (" << u << ", " << v << ") of " << size;
      for (const DrumSurface& other : sim.world().drums())
        if (other.code != drum.code)
          EXPECT_LT(distance(seen, drum.colour), distance(seen, other.colour))
              << drum.code << " looks like " << other.code;
    }
  }
}

TEST(HeadCameraRenderer, IntrinsicsAndSizesFollowTheParameters)
{
  const Simulation sim(description().urdf, description().kit, description().ready, {});
  CameraParams params;
  params.width = 50;
  params.height = 50;
  params.horizontal_fov = 1.0;
  HeadCameraRenderer camera(sim.world(), params);
  const CameraIntrinsics k = camera.intrinsics();
  EXPECT_EQ(k.width, 50);
  EXPECT_NEAR(k.fx, 25.0 / std::tan(0.5), 1e-12);
  EXPECT_DOUBLE_EQ(k.cx, 24.5);
  std::vector<uint8_t> rgb;
  camera.render(sim.world(), rgb);
  EXPECT_EQ(rgb.size(), 50u * 50u * 3u);
  params.optical_frame = "no_such_link";
  EXPECT_THROW(HeadCameraRenderer(sim.world(), params), ModelError);
}

TEST(HeadCameraRenderer, RendersAreDeterministicAndShowTheMotion)
{
  Simulation sim(description().urdf, description().kit, description().ready, {});
  HeadCameraRenderer camera(sim.world(), CameraParams{});
  HeadCameraRenderer other(sim.world(), CameraParams{});
  std::vector<uint8_t> a, b, c;
  camera.render(sim.world(), a);
  other.render(sim.world(), b);
  EXPECT_EQ(a, b);
  sim.setTrajectory(makeDemoTrajectory(description().urdf, description().kit, description().ready, { { 1.5, "SD" } }),
                    0);
  while (sim.timeNs() < 1400000000)
    sim.step();
  camera.render(sim.world(), c);
  EXPECT_NE(a, c);  // the right arm moved over the snare
}
