// Saves what the head camera sees in the ready pose as a PNG, so that a reader can see what the robot sees.
//   save_head_camera URDF KIT READY_POSE_YAML OUT.png [WIDTH HEIGHT [HORIZONTAL_FOV]]
#include "drum_description/description.h"
#include "drum_sim_ode/demo_trajectory.h"
#include "drum_sim_ode/head_camera_renderer.h"
#include "drum_sim_ode/simulation.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>

int main(int argc, char** argv)
{
  if (argc < 5)
  {
    std::fprintf(stderr, "usage: save_head_camera URDF KIT READY_POSE_YAML OUT.png [WIDTH HEIGHT [FOV]]\n");
    return 2;
  }
  try
  {
    const auto kit = drum_description::Kit::fromFile(argv[2]);
    const auto ready = drum_description::readReadyPoseFile(argv[3]);
    drum_sim_ode::Simulation sim(drum_description::readTextFile(argv[1], "URDF"), kit, ready, {}, argv[1]);
    drum_sim_ode::CameraParams camera;
    if (argc >= 7)
    {
      camera.width = std::stoi(argv[5]);
      camera.height = std::stoi(argv[6]);
    }
    if (argc >= 8)
      camera.horizontal_fov = std::stod(argv[7]);
    drum_sim_ode::HeadCameraRenderer renderer(sim.world(), camera);
    std::vector<uint8_t> rgb;
    renderer.render(sim.world(), rgb);
    cv::Mat image(camera.height, camera.width, CV_8UC3, rgb.data());
    cv::Mat bgr;
    cv::cvtColor(image, bgr, cv::COLOR_RGB2BGR);
    if (!cv::imwrite(argv[4], bgr))
      throw std::runtime_error(std::string(argv[4]) + ": cannot write");
    std::printf("wrote %s (%dx%d)\n", argv[4], camera.width, camera.height);
  }
  catch (const std::exception& e)
  {
    std::fprintf(stderr, "save_head_camera: %s\n", e.what());
    return 1;
  }
  return 0;
}
