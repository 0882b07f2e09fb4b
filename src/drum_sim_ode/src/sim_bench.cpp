// Benchmark driver for bench/sim, and a source of demo trajectories for tests.
//
//   sim_bench physics URDF KIT READY_POSE [--seconds S] [--render] [--size N]
//       Simulation (and HeadCameraRenderer at 50 Hz with --render) on the bench groove; prints one JSON line.
//   sim_bench node [--seconds S] [--timeout S] [--save BAG]
//       A ROS node: reads the descriptions from the parameter server, subscribes to every topic drum_sim
//       publishes, sends it the bench groove, waits for /drum_sim/trial_done; prints one JSON line with the
//       real-time factor seen by the subscriber and what arrived. --save: every message that arrived, in the
//       order it arrived, to BAG.
//   sim_bench replay BAG [--timeout S]
//       A ROS node that publishes, from memory, the messages of drum_sim's topics in BAG (what node --save
//       kept), as fast as roscpp takes them, once a subscriber's trajectory arrives: what publishing alone
//       costs, with no simulation. Prints one JSON line with its CPU time.
//   sim_bench trajectory URDF KIT READY_POSE DRUM:TIME...
//       Prints a demo trajectory (makeDemoTrajectory) as JSON.
#include "drum_description/batch_scheduling.h"
#include "drum_description/description.h"
#include "drum_description/ros_parameters.h"
#include "drum_sim_ode/demo_trajectory.h"
#include "drum_sim_ode/head_camera_renderer.h"
#include "drum_sim_ode/simulation.h"

#include <drum_msgs/DrumHits.h>
#include <drum_msgs/TrialDone.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <tf2_msgs/TFMessage.h>
#include <topic_tools/shape_shifter.h>
#include <trajectory_msgs/JointTrajectory.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <functional>
#include <map>

namespace
{

using drum_sim_ode::benchGroove;
using drum_sim_ode::CameraParams;
using drum_sim_ode::DemoStroke;
using drum_sim_ode::HeadCameraRenderer;
using drum_sim_ode::JointTrajectory;
using drum_sim_ode::makeDemoTrajectory;
using drum_sim_ode::Simulation;
using drum_sim_ode::TrajectoryPoint;

double cpuSeconds()
{
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec + t.tv_nsec * 1e-9;
}

// The value after `name` on the command line; empty when it is not there.
std::string textOption(int argc, char** argv, const char* name)
{
  for (int i = 0; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], name) == 0)
      return argv[i + 1];
  return "";
}

double option(int argc, char** argv, const char* name, double fallback)
{
  const std::string value = textOption(argc, argv, name);
  return value.empty() ? fallback : std::stod(value);
}

bool flag(int argc, char** argv, const char* name)
{
  for (int i = 0; i < argc; ++i)
    if (std::strcmp(argv[i], name) == 0)
      return true;
  return false;
}

int physics(int argc, char** argv)
{
  const drum_description::Description d = drum_description::loadDescriptionFiles(argv[2], argv[3], argv[4], "");
  const double seconds = option(argc, argv, "--seconds", 10.0);
  const bool render = flag(argc, argv, "--render");
  Simulation sim(d.urdf, d.kit, d.ready_pose, {}, d.urdf_source);
  const JointTrajectory trajectory = makeDemoTrajectory(d.urdf, d.kit, d.ready_pose, benchGroove(seconds));
  sim.setTrajectory(trajectory, 0);
  std::unique_ptr<HeadCameraRenderer> camera;
  if (render)
  {
    CameraParams params;
    params.width = params.height = static_cast<int>(option(argc, argv, "--size", 64));
    camera = std::make_unique<HeadCameraRenderer>(sim.world(), params);
  }
  std::vector<uint8_t> rgb;
  const int64_t end = std::llround(seconds * 1e9), frame = 20000000;
  double frame_wall = 0.0;
  int frames = 0;
  const auto start = std::chrono::steady_clock::now();
  const double cpu_start = cpuSeconds();
  while (sim.timeNs() < end)
  {
    sim.step();
    if (camera && sim.timeNs() % frame == 0)
    {
      const auto f0 = std::chrono::steady_clock::now();
      camera->render(sim.world(), rgb);
      frame_wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - f0).count();
      ++frames;
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double cpu = cpuSeconds() - cpu_start;
  const auto& c = sim.stepCounts();
  const double group_steps = static_cast<double>(c.fast + c.contact + c.limit + c.torque + c.disabled);
  std::printf(
      "{\"sim_s\": %.3f, \"wall_s\": %.4f, \"rtf\": %.2f, \"cpu_s\": %.4f, \"rtf_cpu\": %.2f, "
      "\"step_us\": %.3f, \"frame_us\": %.1f, \"frames\": %d, \"hits\": %zu, \"strokes\": %zu, "
      "\"fast_share\": %.3f}\n",
      sim.timeNs() * 1e-9, wall, sim.timeNs() * 1e-9 / wall, cpu, sim.timeNs() * 1e-9 / cpu,
      (wall - frame_wall) / static_cast<double>(sim.stepCount()) * 1e6, frames ? frame_wall / frames * 1e6 : 0.0,
      frames, sim.hits().size(), benchGroove(seconds).size(), group_steps > 0 ? c.fast / group_steps : 0.0);
  return 0;
}

int trajectory(int argc, char** argv)
{
  const drum_description::Description d = drum_description::loadDescriptionFiles(argv[2], argv[3], argv[4], "");
  std::vector<DemoStroke> strokes;
  for (int i = 5; i < argc; ++i)
  {
    const std::string arg = argv[i];
    const auto colon = arg.find(':');
    if (colon == std::string::npos)
      throw std::runtime_error("strokes are DRUM:TIME, got '" + arg + "'");
    strokes.push_back({ std::stod(arg.substr(colon + 1)), arg.substr(0, colon) });
  }
  const JointTrajectory t = makeDemoTrajectory(d.urdf, d.kit, d.ready_pose, strokes);
  std::printf("{\"joint_names\": [");
  for (std::size_t j = 0; j < t.joint_names.size(); ++j)
    std::printf("%s\"%s\"", j ? ", " : "", t.joint_names[j].c_str());
  std::printf("], \"points\": [");
  auto list = [](const std::vector<double>& v) {
    std::string out = "[";
    char buf[32];
    for (std::size_t i = 0; i < v.size(); ++i)
    {
      std::snprintf(buf, sizeof(buf), "%s%.17g", i ? ", " : "", v[i]);
      out += buf;
    }
    return out + "]";
  };
  for (std::size_t k = 0; k < t.points.size(); ++k)
    std::printf("%s{\"time_from_start_ns\": %lld, \"positions\": %s, \"velocities\": %s, \"accelerations\": %s}",
                k ? ", " : "", static_cast<long long>(t.points[k].time_from_start_ns),
                list(t.points[k].positions).c_str(), list(t.points[k].velocities).c_str(),
                list(t.points[k].accelerations).c_str());
  std::printf("]}\n");
  return 0;
}

int node(int argc, char** argv)
{
  ros::init(argc, argv, "sim_bench", ros::init_options::AnonymousName);
  ros::NodeHandle nh;
  const double seconds = option(argc, argv, "--seconds", 10.0);
  const double timeout = option(argc, argv, "--timeout", 120.0);
  const drum_description::Description d = drum_description::loadDescription(
      drum_description::readParameters(nh, { "robot_description", "kit_description", "ready_pose" }), false);
  const JointTrajectory t = makeDemoTrajectory(d.urdf, d.kit, d.ready_pose, benchGroove(seconds));

  const std::string save = textOption(argc, argv, "--save");
  std::vector<std::function<void(rosbag::Bag&)>> arrived;  // with --save: each message's write, in arrival order
  const auto keep = [&](const std::string& topic, const auto& message) {
    if (!save.empty())
      arrived.emplace_back([topic, message, at = arrived.size()](rosbag::Bag& bag) {
        bag.write(topic, ros::Time(1, 0) + ros::Duration(0, static_cast<int32_t>(at)), *message);
      });
  };
  std::size_t clocks = 0, states = 0, images = 0, infos = 0, tfs = 0, windows = 0, hits = 0;
  int64_t first_window_start = -1, last_window_end = -1;
  bool tiled = true;
  drum_msgs::TrialDone done;
  bool finished = false;
  ros::Subscriber s1 = nh.subscribe<rosgraph_msgs::Clock>("/clock", 0, [&](const rosgraph_msgs::Clock::ConstPtr& m) {
    ++clocks;
    keep("/clock", m);
  });
  ros::Subscriber s2 =
      nh.subscribe<sensor_msgs::JointState>("/joint_states", 0, [&](const sensor_msgs::JointState::ConstPtr& m) {
        ++states;
        keep("/joint_states", m);
      });
  ros::Subscriber s3 =
      nh.subscribe<sensor_msgs::Image>("/head_camera/image_raw", 0, [&](const sensor_msgs::Image::ConstPtr& m) {
        ++images;
        keep("/head_camera/image_raw", m);
      });
  ros::Subscriber s4 = nh.subscribe<sensor_msgs::CameraInfo>("/head_camera/camera_info", 0,
                                                             [&](const sensor_msgs::CameraInfo::ConstPtr& m) {
                                                               ++infos;
                                                               keep("/head_camera/camera_info", m);
                                                             });
  ros::Subscriber s5 = nh.subscribe<tf2_msgs::TFMessage>("/tf", 0, [&](const tf2_msgs::TFMessage::ConstPtr& m) {
    ++tfs;
    keep("/tf", m);
  });
  ros::Subscriber s6 = nh.subscribe<drum_msgs::DrumHits>("/drum/hits", 0, [&](const drum_msgs::DrumHits::ConstPtr& m) {
    ++windows;
    keep("/drum/hits", m);
    hits += m->hits.size();
    if (first_window_start < 0)
      first_window_start = static_cast<int64_t>(m->window_start.toNSec());
    else
      tiled = tiled && static_cast<int64_t>(m->window_start.toNSec()) == last_window_end;
    last_window_end = static_cast<int64_t>(m->window_end.toNSec());
  });
  ros::Subscriber s7 =
      nh.subscribe<drum_msgs::TrialDone>("/drum_sim/trial_done", 10, [&](const drum_msgs::TrialDone::ConstPtr& m) {
        done = *m;
        keep("/drum_sim/trial_done", m);
        finished = true;
      });
  ros::Publisher pub = nh.advertise<trajectory_msgs::JointTrajectory>("/drum_sim/joint_trajectory", 1, true);

  trajectory_msgs::JointTrajectory msg;
  msg.joint_names = t.joint_names;
  for (const TrajectoryPoint& p : t.points)
  {
    trajectory_msgs::JointTrajectoryPoint q;
    q.positions = p.positions;
    q.velocities = p.velocities;
    q.accelerations = p.accelerations;
    q.time_from_start.fromNSec(p.time_from_start_ns);
    msg.points.push_back(q);
  }
  // Wait until drum_sim hears us, then send (stamp 0: start now).
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(timeout);
  while (ros::ok() && pub.getNumSubscribers() == 0 && ros::WallTime::now() < give_up)
    ros::WallDuration(0.01).sleep();
  ros::AsyncSpinner spinner(1);
  spinner.start();
  const ros::WallTime sent = ros::WallTime::now();
  pub.publish(msg);
  while (ros::ok() && !finished && ros::WallTime::now() < give_up)
    ros::WallDuration(0.001).sleep();
  const double wall = (ros::WallTime::now() - sent).toSec();
  ros::WallDuration(0.3).sleep();  // stragglers
  spinner.stop();
  if (!finished)
    throw std::runtime_error("no trial_done before the timeout");
  if (!save.empty())
  {
    rosbag::Bag bag(save, rosbag::bagmode::Write);
    for (const auto& write : arrived)
      write(bag);
  }
  const double sim_s = (done.end - done.start).toSec();  // the trial started when it was sent (stamp 0)
  std::printf(
      "{\"sim_s\": %.3f, \"wall_s\": %.4f, \"rtf\": %.2f, \"trial_ok\": %s, \"hits\": %u, "
      "\"received\": {\"clock\": %zu, \"joint_states\": %zu, \"image_raw\": %zu, \"camera_info\": %zu, "
      "\"tf\": %zu, \"hits_windows\": %zu, \"hits\": %zu}, \"windows_tile\": %s}\n",
      sim_s, wall, sim_s / wall, done.ok ? "true" : "false", done.hits, clocks, states, images, infos, tfs, windows,
      hits,
      tiled && first_window_start == static_cast<int64_t>(done.start.toNSec()) &&
              last_window_end == static_cast<int64_t>(done.end.toNSec())
          ? "true"
          : "false");
  return done.ok ? 0 : 1;
}

// The topics drum_sim publishes while a trial runs (/tf_static is latched once, before).
const std::vector<std::string> kNodeTopics{
  "/clock", "/joint_states", "/head_camera/image_raw", "/head_camera/camera_info",
  "/tf",    "/drum/hits",    "/drum_sim/trial_done"
};

int replay(int argc, char** argv)
{
  drum_description::scheduleAsBatchJob("sim_bench");  // as drum_sim runs
  ros::init(argc, argv, "sim_bench_replay", ros::init_options::AnonymousName);
  ros::NodeHandle nh;
  const double timeout = option(argc, argv, "--timeout", 120.0);
  std::map<std::string, ros::Publisher> publishers;
  std::vector<std::pair<ros::Publisher*, topic_tools::ShapeShifter::ConstPtr>> messages;
  {
    rosbag::Bag bag(argv[2]);
    ros::Time last_clock;
    for (const rosbag::MessageInstance& m : rosbag::View(bag, rosbag::TopicQuery(kNodeTopics)))
    {
      if (const auto clock = m.instantiate<rosgraph_msgs::Clock>())
      {
        if (clock->clock <= last_clock)
          continue;  // the paused node repeating its time (in wall time) before or after the trial
        last_clock = clock->clock;
      }
      auto message = m.instantiate<topic_tools::ShapeShifter>();
      auto found = publishers.find(m.getTopic());
      if (found == publishers.end())  // queue 0: none dropped, however far the network thread falls behind
        found = publishers.emplace(m.getTopic(), message->advertise(nh, m.getTopic(), 0)).first;
      messages.emplace_back(&found->second, message);
    }
  }
  if (publishers.size() != kNodeTopics.size())
    throw std::runtime_error(std::string(argv[2]) + ": not every topic of drum_sim is in the bag");
  std::atomic<bool> asked(false);  // set on the spinner's thread
  ros::Subscriber start = nh.subscribe<trajectory_msgs::JointTrajectory>(
      "/drum_sim/joint_trajectory", 1, [&](const trajectory_msgs::JointTrajectory::ConstPtr&) { asked = true; });
  ros::AsyncSpinner spinner(1);
  spinner.start();
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(timeout);
  const auto connected = [&] {
    return std::all_of(publishers.begin(), publishers.end(),
                       [](const auto& p) { return p.second.getNumSubscribers() > 0; });
  };
  while (ros::ok() && !(asked && connected()) && ros::WallTime::now() < give_up)
    ros::WallDuration(0.001).sleep();
  if (!asked || !connected())
    throw std::runtime_error("no subscriber on every topic, and no trajectory, before the timeout");
  const auto start_wall = std::chrono::steady_clock::now();
  const double cpu_start = cpuSeconds();
  for (const auto& [publisher, message] : messages)
    publisher->publish(message);
  const double publish_wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_wall).count();
  ros::WallDuration(0.5).sleep();  // roscpp's network thread sends what is queued
  const double cpu = cpuSeconds() - cpu_start;
  spinner.stop();
  std::printf("{\"messages\": %zu, \"publish_wall_s\": %.4f, \"cpu_s\": %.4f}\n", messages.size(), publish_wall, cpu);
  return 0;
}

}  // namespace

int main(int argc, char** argv)
{
  try
  {
    const std::string mode = argc > 1 ? argv[1] : "";
    if (mode == "physics" && argc >= 5)
      return physics(argc, argv);
    if (mode == "trajectory" && argc >= 5)
      return trajectory(argc, argv);
    if (mode == "node")
      return node(argc, argv);
    if (mode == "replay" && argc >= 3)
      return replay(argc, argv);
    std::fprintf(stderr,
                 "usage: sim_bench physics|trajectory URDF KIT READY_POSE ... | sim_bench node [--seconds S] | "
                 "sim_bench replay BAG\n");
    return 2;
  }
  catch (const std::exception& e)
  {
    std::fprintf(stderr, "sim_bench: %s\n", e.what());
    return 1;
  }
}
