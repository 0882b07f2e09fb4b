// The head camera: off-screen OpenGL with OSMesa (llvmpipe on the CPU; no X server, no GPU). Draws the robot's
// URDF visuals (boxes, cylinders, spheres in their material colours), the drums (playing surface in the kit
// colour over a darker shell), a floor and a sky, with one directional light, as seen from a camera link's
// optical frame (z forward, x right, y down, as ROS cameras). Images are rgb8, row 0 at the top. ROS-free.
#pragma once

#include "drum_sim_ode/robot_world.h"

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace drum_sim_ode
{

struct CameraParams
{
  int width = 64;
  int height = 64;
  double horizontal_fov = 1.3;  // rad
  double near_clip = 0.05;      // m
  double far_clip = 10.0;       // m
  std::string optical_frame = "head_camera_optical";
  double floor_height = -0.93;  // m in the base frame (Baxter's pedestal stands on it)
  std::array<double, 3> floor_colour{ 0.45, 0.42, 0.38 };
  std::array<double, 3> sky_colour{ 0.75, 0.80, 0.86 };
  int cylinder_sides = 0;  // tessellation of cylinders (spheres: half); 0: from the image width
};

// Pinhole intrinsics of the rendered image, as sensor_msgs/CameraInfo K holds them (pixel centres at integers).
struct CameraIntrinsics
{
  int width = 0;
  int height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
};

class HeadCameraRenderer
{
public:
  // Builds the scene (display lists) from the world's links and drums. Throws ModelError when OSMesa cannot
  // make a context or the optical frame is not a link of the robot.
  HeadCameraRenderer(const RobotWorld& world, const CameraParams& params);
  ~HeadCameraRenderer();
  HeadCameraRenderer(const HeadCameraRenderer&) = delete;
  HeadCameraRenderer& operator=(const HeadCameraRenderer&) = delete;

  const CameraParams& params() const { return params_; }
  CameraIntrinsics intrinsics() const;

  // Renders the world as it is now into rgb (width * height * 3 bytes, row 0 at the top).
  void render(const RobotWorld& world, std::vector<uint8_t>& rgb);
  // The same from an explicit camera pose (optical frame in the base frame) and body poses.
  void render(const KDL::Frame& camera, const std::vector<KDL::Frame>& body_poses, std::vector<uint8_t>& rgb);

private:
  struct Impl;
  CameraParams params_;
  int camera_link_ = -1;
  std::unique_ptr<Impl> impl_;
};

}  // namespace drum_sim_ode
