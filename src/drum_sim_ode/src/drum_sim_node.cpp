// drum_sim: the ODE simulator node that replaces Gazebo. Reads parameters, builds the ROS-free Simulation,
// HeadCameraRenderer and TrialRunner, and wires them to topics; everything about physics, time and the trial
// protocol lives in the library. Parameters are documented in config/sim.yaml.
#include "drum_sim_ode/head_camera_renderer.h"
#include "drum_sim_ode/simulation.h"
#include "drum_sim_ode/trial_runner.h"

#include <drum_msgs/DrumHits.h>
#include <drum_msgs/TrialDone.h>
#include <ros/master.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <tf2_msgs/TFMessage.h>
#include <trajectory_msgs/JointTrajectory.h>

#include <cmath>
#include <cstdio>
#include <ctime>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace
{

using drum_sim_ode::ModelError;

// A parameter problem; what() names the parameter.
class ParamError : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

class Params
{
public:
  explicit Params(const ros::NodeHandle& nh) : nh_(nh) {}

  double number(const std::string& name, double fallback, double lo, double hi) const
  {
    XmlRpc::XmlRpcValue v;
    if (!nh_.getParam(name, v))
      return fallback;
    double x;
    if (v.getType() == XmlRpc::XmlRpcValue::TypeDouble)
      x = static_cast<double>(v);
    else if (v.getType() == XmlRpc::XmlRpcValue::TypeInt)
      x = static_cast<int>(v);
    else
      throw ParamError(where(name) + " must be a number");
    if (!std::isfinite(x) || x < lo || x > hi)
      throw ParamError(where(name) + " = " + std::to_string(x) + " must lie in [" + std::to_string(lo) + ", " +
                       std::to_string(hi) + "]");
    return x;
  }

  int integer(const std::string& name, int fallback, int lo, int hi) const
  {
    XmlRpc::XmlRpcValue v;
    if (!nh_.getParam(name, v))
      return fallback;
    if (v.getType() != XmlRpc::XmlRpcValue::TypeInt)
      throw ParamError(where(name) + " must be an integer");
    const int x = static_cast<int>(v);
    if (x < lo || x > hi)
      throw ParamError(where(name) + " = " + std::to_string(x) + " must lie in [" + std::to_string(lo) + ", " +
                       std::to_string(hi) + "]");
    return x;
  }

  bool flag(const std::string& name, bool fallback) const
  {
    XmlRpc::XmlRpcValue v;
    if (!nh_.getParam(name, v))
      return fallback;
    if (v.getType() != XmlRpc::XmlRpcValue::TypeBoolean)
      throw ParamError(where(name) + " must be true or false");
    return static_cast<bool>(v);
  }

  std::string text(const std::string& name, const std::string& fallback) const
  {
    XmlRpc::XmlRpcValue v;
    if (!nh_.getParam(name, v))
      return fallback;
    if (v.getType() != XmlRpc::XmlRpcValue::TypeString)
      throw ParamError(where(name) + " must be a string");
    return static_cast<std::string>(v);
  }

  std::vector<std::string> texts(const std::string& name) const
  {
    XmlRpc::XmlRpcValue v;
    std::vector<std::string> out;
    if (!nh_.getParam(name, v))
      return out;
    if (v.getType() != XmlRpc::XmlRpcValue::TypeArray)
      throw ParamError(where(name) + " must be a list of strings");
    for (int i = 0; i < v.size(); ++i)
    {
      if (v[i].getType() != XmlRpc::XmlRpcValue::TypeString)
        throw ParamError(where(name) + " must be a list of strings");
      out.push_back(static_cast<std::string>(v[i]));
    }
    return out;
  }

  std::string where(const std::string& name) const { return "parameter " + nh_.resolveName(name); }

private:
  ros::NodeHandle nh_;
};

int64_t seconds(double s) { return std::llround(s * 1e9); }
int64_t period(double rate_hz) { return rate_hz > 0.0 ? std::llround(1e9 / rate_hz) : 0; }

ros::Time rosTime(int64_t ns)
{
  ros::Time t;
  t.fromNSec(static_cast<uint64_t>(ns));
  return t;
}

geometry_msgs::Transform toTransform(const KDL::Frame& f)
{
  geometry_msgs::Transform t;
  t.translation.x = f.p.x();
  t.translation.y = f.p.y();
  t.translation.z = f.p.z();
  f.M.GetQuaternion(t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w);
  return t;
}

// Publishes what the TrialRunner hands out. Messages are kept and refilled so that a publish costs little
// more than its serialisation.
class RosOutputs : public drum_sim_ode::RunnerOutputs
{
public:
  RosOutputs(ros::NodeHandle& nh, const drum_sim_ode::Simulation& sim, drum_sim_ode::HeadCameraRenderer* camera)
    : camera_(camera)
  {
    // queue_size 0: unbounded, so a slow subscriber delays delivery but never loses a message.
    clock_pub_ = nh.advertise<rosgraph_msgs::Clock>("/clock", 0);
    joint_pub_ = nh.advertise<sensor_msgs::JointState>("/joint_states", 0);
    tf_pub_ = nh.advertise<tf2_msgs::TFMessage>("/tf", 0);
    tf_static_pub_ = nh.advertise<tf2_msgs::TFMessage>("/tf_static", 1, true);
    hits_pub_ = nh.advertise<drum_msgs::DrumHits>("/drum/hits", 0);
    done_pub_ = nh.advertise<drum_msgs::TrialDone>("/drum_sim/trial_done", 0);
    if (camera_)
    {
      image_pub_ = nh.advertise<sensor_msgs::Image>("/head_camera/image_raw", 0);
      info_pub_ = nh.advertise<sensor_msgs::CameraInfo>("/head_camera/camera_info", 0);
    }

    joint_msg_.name = sim.jointNames();
    const std::size_t n = joint_msg_.name.size();
    joint_msg_.position.resize(n);
    joint_msg_.velocity.resize(n);
    joint_msg_.effort.resize(n);

    const drum_sim_ode::RobotWorld& world = sim.world();
    for (const drum_sim_ode::JointInfo& j : world.joints())
    {
      geometry_msgs::TransformStamped t;
      t.header.frame_id = j.parent_link;
      t.child_frame_id = j.child_link;
      tf_msg_.transforms.push_back(t);
    }
    tf2_msgs::TFMessage fixed;
    for (const drum_sim_ode::LinkInfo& link : world.links())
      if (!link.parent.empty() && link.joint < 0)
      {
        geometry_msgs::TransformStamped t;
        t.header.frame_id = link.parent;
        t.child_frame_id = link.name;
        t.transform = toTransform(link.origin);
        fixed.transforms.push_back(t);
      }
    for (const drum_sim_ode::DrumSurface& d : world.drums())
    {
      geometry_msgs::TransformStamped t;
      t.header.frame_id = world.baseLink();
      t.child_frame_id = "drum_" + d.code;
      t.transform = toTransform(d.pose);
      fixed.transforms.push_back(t);
    }
    tf_static_pub_.publish(fixed);

    if (camera_)
    {
      const drum_sim_ode::CameraIntrinsics k = camera_->intrinsics();
      image_msg_.header.frame_id = camera_->params().optical_frame;
      image_msg_.width = k.width;
      image_msg_.height = k.height;
      image_msg_.encoding = "rgb8";
      image_msg_.is_bigendian = 0;
      image_msg_.step = 3 * k.width;
      info_msg_.header.frame_id = camera_->params().optical_frame;
      info_msg_.width = k.width;
      info_msg_.height = k.height;
      info_msg_.distortion_model = "plumb_bob";
      info_msg_.D.assign(5, 0.0);
      info_msg_.K = { k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1 };
      info_msg_.R = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
      info_msg_.P = { k.fx, 0, k.cx, 0, 0, k.fy, k.cy, 0, 0, 0, 1, 0 };
    }
  }

  void publishClock(int64_t t) override
  {
    rosgraph_msgs::Clock c;
    c.clock = rosTime(t);
    clock_pub_.publish(c);
  }

  void publishJointState(int64_t t, const drum_sim_ode::Simulation& sim) override
  {
    joint_msg_.header.stamp = rosTime(t);
    joint_msg_.position = sim.positions();
    joint_msg_.velocity = sim.velocities();
    joint_msg_.effort = sim.efforts();
    joint_pub_.publish(joint_msg_);
  }

  void publishTf(int64_t t, const drum_sim_ode::Simulation& sim) override
  {
    const ros::Time stamp = rosTime(t);
    for (std::size_t j = 0; j < tf_msg_.transforms.size(); ++j)
    {
      tf_msg_.transforms[j].header.stamp = stamp;
      tf_msg_.transforms[j].transform = toTransform(sim.world().jointTransform(static_cast<int>(j), sim.positions()[j]));
    }
    tf_pub_.publish(tf_msg_);
  }

  void publishCamera(int64_t t, const drum_sim_ode::Simulation& sim) override
  {
    if (!camera_)
      return;
    camera_->render(sim.world(), image_msg_.data);
    image_msg_.header.stamp = rosTime(t);
    info_msg_.header.stamp = image_msg_.header.stamp;
    image_pub_.publish(image_msg_);
    info_pub_.publish(info_msg_);
  }

  void publishHits(const drum_sim_ode::HitsWindow& w) override
  {
    drum_msgs::DrumHits msg;
    msg.header.stamp = rosTime(w.end_ns);
    msg.window_start = rosTime(w.start_ns);
    msg.window_end = rosTime(w.end_ns);
    for (const drum_sim_ode::DrumHit& h : w.hits)
    {
      drum_msgs::DrumHit hit;
      hit.stamp = rosTime(h.stamp_ns);
      hit.drum = h.drum;
      hit.stick = h.stick;
      hit.speed = h.speed;
      hit.position.x = h.position.x();
      hit.position.y = h.position.y();
      hit.position.z = h.position.z();
      msg.hits.push_back(hit);
    }
    hits_pub_.publish(msg);
  }

  void publishTrialDone(const drum_sim_ode::TrialReport& r) override
  {
    drum_msgs::TrialDone msg;
    msg.header.stamp = rosTime(r.end_ns);
    msg.trial = r.trial;
    msg.start = rosTime(r.start_ns);
    msg.end = rosTime(r.end_ns);
    msg.hits = r.hits;
    msg.ok = r.ok;
    msg.message = r.message;
    done_pub_.publish(msg);
    if (r.ok)
      ROS_INFO("trial %u done: %.3f s to %.3f s of sim time, %u hits", r.trial, r.start_ns * 1e-9, r.end_ns * 1e-9,
               r.hits);
  }

  // The publisher of a topic this node advertises, for wait_for_subscribers.
  const ros::Publisher* publisher(const std::string& topic) const
  {
    for (const ros::Publisher* p : { &clock_pub_, &joint_pub_, &tf_pub_, &tf_static_pub_, &hits_pub_, &done_pub_,
                                     &image_pub_, &info_pub_ })
      if (*p && p->getTopic() == topic)
        return p;
    return nullptr;
  }

private:
  drum_sim_ode::HeadCameraRenderer* camera_;
  ros::Publisher clock_pub_, joint_pub_, tf_pub_, tf_static_pub_, hits_pub_, done_pub_, image_pub_, info_pub_;
  sensor_msgs::JointState joint_msg_;
  tf2_msgs::TFMessage tf_msg_;
  sensor_msgs::Image image_msg_;
  sensor_msgs::CameraInfo info_msg_;
};

// The nodes the master lists as subscribers of each topic; empty where the master cannot be asked.
std::map<std::string, std::set<std::string>> masterSubscribers()
{
  XmlRpc::XmlRpcValue args, result, payload;
  args[0] = ros::this_node::getName();
  std::map<std::string, std::set<std::string>> subscribers;
  if (!ros::master::execute("getSystemState", args, result, payload, false) || payload.size() < 2)
    return subscribers;
  XmlRpc::XmlRpcValue& subscribed = payload[1];
  for (int i = 0; i < subscribed.size(); ++i)
    for (int k = 0; k < subscribed[i][1].size(); ++k)
      subscribers[static_cast<std::string>(subscribed[i][0])].insert(static_cast<std::string>(subscribed[i][1][k]));
  return subscribers;
}

// True once each publisher has a subscriber and is connected to every subscriber the master lists (a
// recorder that is connected does not stand for a synth that is not yet: it would miss the first hits),
// and every node of `nodes` subscribes to one of them (when all start at once, as in a launch file).
bool everySubscriberConnected(const std::vector<const ros::Publisher*>& publishers,
                              const std::vector<std::string>& nodes)
{
  if (publishers.empty())
    return true;
  for (const ros::Publisher* p : publishers)
    if (p->getNumSubscribers() == 0)
      return false;
  const auto listed = masterSubscribers();
  std::set<std::string> subscribed;
  for (const ros::Publisher* p : publishers)
  {
    const auto it = listed.find(p->getTopic());
    if (it == listed.end() || p->getNumSubscribers() < it->second.size())
      return false;
    subscribed.insert(it->second.begin(), it->second.end());
  }
  for (const std::string& node : nodes)
    if (!subscribed.count(node))
      return false;
  return true;
}

drum_sim_ode::JointTrajectory fromMessage(const trajectory_msgs::JointTrajectory& msg)
{
  drum_sim_ode::JointTrajectory t;
  t.joint_names = msg.joint_names;
  for (const trajectory_msgs::JointTrajectoryPoint& p : msg.points)
  {
    drum_sim_ode::TrajectoryPoint q;
    q.time_from_start_ns = p.time_from_start.toNSec();
    q.positions = p.positions;
    q.velocities = p.velocities;
    q.accelerations = p.accelerations;
    t.points.push_back(std::move(q));
  }
  return t;
}

double cpuSeconds()
{
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec + t.tv_nsec * 1e-9;
}

}  // namespace

int main(int argc, char** argv)
{
  setvbuf(stdout, nullptr, _IOLBF, 0);  // log lines reach a pipe (roslaunch, a script) as they happen
  ros::init(argc, argv, "drum_sim");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  const Params param(pnh);

  drum_sim_ode::SimulationParams sim_params;
  drum_sim_ode::RunnerParams runner_params;
  drum_sim_ode::CameraParams camera_params;
  double real_time_factor = 0.0, paused_clock_rate = 100.0, exit_delay = 0.5;
  bool exit_when_done = false, camera_enabled = true;
  std::vector<std::string> wait_for, wait_for_nodes;
  std::unique_ptr<drum_sim_ode::Simulation> sim;
  std::unique_ptr<drum_sim_ode::HeadCameraRenderer> camera;
  try
  {
    const double step = param.number("physics_step", 0.001, 1e-5, 0.01);
    sim_params.step_ns = seconds(step);
    sim_params.world.gravity = param.number("gravity", -9.81, -100.0, 100.0);
    sim_params.world.solver = param.text("solver", "dantzig");
    if (sim_params.world.solver != "dantzig" && sim_params.world.solver != "quick")
      throw ParamError(param.where("solver") + " must be 'dantzig' or 'quick'");
    sim_params.world.quick_iterations = param.integer("quick_iterations", 50, 1, 10000);
    sim_params.world.erp = param.number("erp", 0.2, 0.0, 1.0);
    sim_params.world.cfm = param.number("cfm", 1e-9, 0.0, 1.0);
    sim_params.world.contact_friction = param.number("contact_friction", 0.6, 0.0, 100.0);
    sim_params.world.contact_bounce_velocity = param.number("contact_bounce_velocity", 0.05, 0.0, 10.0);
    sim_params.world.surface_thickness = param.number("surface_thickness", 0.02, 1e-4, 1.0);
    sim_params.controller.position_gain = param.number("position_gain", 200.0, 0.0, 1e6);
    sim_params.controller.gravity_compensation = param.flag("gravity_compensation", true);
    sim_params.rearm_height = param.number("rearm_height", 0.005, 0.0, 1.0);
    sim_params.fast_path = param.flag("fast_path", true);

    real_time_factor = param.number("real_time_factor", 0.0, 0.0, 1000.0);
    runner_params.clock_period_ns = period(param.number("clock_rate", 50.0, 0.0, 1e6));
    paused_clock_rate = param.number("paused_clock_rate", 100.0, 0.1, 1000.0);
    runner_params.joint_state_period_ns = period(param.number("joint_state_rate", 200.0, 0.0, 1e6));
    runner_params.tf_period_ns = period(param.number("tf_rate", 50.0, 0.0, 1e6));
    runner_params.hits_window_ns = seconds(param.number("hits_window", 0.01, 1e-6, 10.0));
    runner_params.tail_ns = seconds(param.number("tail", 0.5, 0.0, 3600.0));
    exit_when_done = param.flag("exit_when_done", false);
    exit_delay = param.number("exit_delay", 0.5, 0.0, 60.0);
    wait_for = param.texts("wait_for_subscribers");
    for (const std::string& node : param.texts("wait_for_nodes"))
      wait_for_nodes.push_back(ros::names::resolve(node));

    const double camera_rate = param.number("camera/rate", 50.0, 0.0, 1e6);
    camera_enabled = camera_rate > 0.0;
    runner_params.camera_period_ns = period(camera_rate);
    const int camera_size = param.integer("camera/size", 64, 1, 4096);
    camera_params.width = param.integer("camera/width", camera_size, 1, 4096);
    camera_params.height = param.integer("camera/height", camera_size, 1, 4096);
    camera_params.horizontal_fov = param.number("camera/horizontal_fov", 1.3, 0.01, 3.0);
    camera_params.optical_frame = param.text("camera/frame", "head_camera_optical");
    camera_params.floor_height = param.number("camera/floor_height", -0.93, -100.0, 100.0);
    try
    {
      drum_sim_ode::validateRunnerParams(runner_params, sim_params.step_ns);
    }
    catch (const ModelError& e)  // "name: problem", the name relative to this node's namespace
    {
      throw ParamError("parameter " + pnh.resolveName(std::string(e.what()).substr(0, std::string(e.what()).find(':'))) +
                       std::string(e.what()).substr(std::string(e.what()).find(':')));
    }

    std::string urdf, kit_text;
    if (!nh.getParam("robot_description", urdf))
      throw ParamError("parameter " + nh.resolveName("robot_description") +
                       " is missing or not a string (drum_description/launch/description.launch loads it)");
    if (!nh.getParam("kit_description", kit_text))
      throw ParamError("parameter " + nh.resolveName("kit_description") +
                       " is missing or not a string (drum_description/launch/description.launch loads it)");
    const drum_description::Kit kit = drum_description::Kit::fromString(kit_text, "kit_description");
    XmlRpc::XmlRpcValue ready_param;
    std::map<std::string, double> ready;
    if (!nh.getParam("ready_pose", ready_param) || ready_param.getType() != XmlRpc::XmlRpcValue::TypeStruct)
      throw ParamError("parameter " + nh.resolveName("ready_pose") +
                       " is missing or not a map joint -> angle (description.launch loads config/ready_pose.yaml)");
    for (auto& entry : ready_param)
    {
      XmlRpc::XmlRpcValue& v = entry.second;
      if (v.getType() == XmlRpc::XmlRpcValue::TypeDouble)
        ready[entry.first] = static_cast<double>(v);
      else if (v.getType() == XmlRpc::XmlRpcValue::TypeInt)
        ready[entry.first] = static_cast<int>(v);
      else
        throw ParamError("parameter " + nh.resolveName("ready_pose/" + entry.first) + " must be a number");
    }
    sim = std::make_unique<drum_sim_ode::Simulation>(urdf, kit, ready, sim_params, "parameter " +
                                                                                           nh.resolveName("robot_description"));
    if (camera_enabled)
      camera = std::make_unique<drum_sim_ode::HeadCameraRenderer>(sim->world(), camera_params);
  }
  catch (const std::exception& e)
  {
    ROS_FATAL("drum_sim: %s", e.what());
    std::fprintf(stderr, "drum_sim: %s\n", e.what());
    return 2;
  }

  RosOutputs outputs(nh, *sim, camera.get());
  drum_sim_ode::TrialRunner runner(*sim, runner_params, outputs);
  std::vector<const ros::Publisher*> waited;
  for (const std::string& topic : wait_for)
  {
    const ros::Publisher* p = outputs.publisher(nh.resolveName(topic));
    if (!p)
    {
      ROS_FATAL("drum_sim: %s names '%s', which is not a topic this node publishes",
                param.where("wait_for_subscribers").c_str(), topic.c_str());
      std::fprintf(stderr, "drum_sim: %s names '%s', which is not a topic this node publishes\n",
                   param.where("wait_for_subscribers").c_str(), topic.c_str());
      return 2;
    }
    waited.push_back(p);
  }

  ros::Subscriber sub = nh.subscribe<trajectory_msgs::JointTrajectory>(
      "/drum_sim/joint_trajectory", 10, [&](const trajectory_msgs::JointTrajectory::ConstPtr& msg) {
        const std::string reason = runner.submit(fromMessage(*msg), static_cast<int64_t>(msg->header.stamp.toNSec()));
        if (!reason.empty())
          ROS_ERROR("drum_sim: trajectory rejected: %s", reason.c_str());
        else
          ROS_INFO("drum_sim: trajectory of %zu points accepted; trial %u runs from %.3f s to %.3f s of sim time",
                   msg->points.size(), runner.trialsStarted(), sim->trajectoryStartNs() * 1e-9,
                   runner.trialEndNs() * 1e-9);
      });

  ROS_INFO("drum_sim: %zu joints, %zu drums, physics step %.4f s, paused at %.3f s; waiting for a trajectory on %s",
           sim->jointNames().size(), sim->world().drums().size(), sim_params.step_ns * 1e-9, runner.now() * 1e-9,
           sub.getTopic().c_str());

  const ros::WallDuration paused_clock_period(1.0 / paused_clock_rate);
  ros::WallTime last_paused_clock, last_connection_check;
  ros::WallTime run_wall_start;
  double run_cpu_start = 0.0;
  int64_t run_sim_start = 0;
  const int64_t spin_every = std::max<int64_t>(1, 10000000 / sim_params.step_ns);  // every 10 ms of sim time
  int64_t steps_since_spin = 0;
  while (ros::ok())
  {
    if (runner.state() != drum_sim_ode::TrialRunner::State::Running)
    {
      ros::spinOnce();
      if (runner.state() == drum_sim_ode::TrialRunner::State::Ready)
      {
        const ros::WallTime wall = ros::WallTime::now();
        if (wall - last_connection_check >= ros::WallDuration(0.02))  // each check asks the master
        {
          last_connection_check = wall;
          if (everySubscriberConnected(waited, wait_for_nodes))
          {
            runner.start();
            run_wall_start = ros::WallTime::now();
            run_cpu_start = cpuSeconds();
            run_sim_start = runner.now();
            continue;
          }
        }
        ROS_INFO_THROTTLE(5.0, "drum_sim: waiting for subscribers of every topic in %s",
                          param.where("wait_for_subscribers").c_str());
      }
      const ros::WallTime now = ros::WallTime::now();
      if (now - last_paused_clock >= paused_clock_period)
      {
        outputs.publishClock(runner.now());  // late joiners learn the time
        last_paused_clock = now;
      }
      ros::WallDuration(0.001).sleep();
      continue;
    }

    const bool done = runner.step();
    if (++steps_since_spin >= spin_every)
    {
      steps_since_spin = 0;
      ros::spinOnce();  // a trajectory now is rejected (and says so); it changes nothing of this trial
    }
    if (real_time_factor > 0.0)
    {
      const ros::WallTime due =
          run_wall_start + ros::WallDuration((runner.now() - run_sim_start) * 1e-9 / real_time_factor);
      const ros::WallTime now = ros::WallTime::now();
      if (due > now)
        (due - now).sleep();
    }
    if (done)
    {
      const double wall = (ros::WallTime::now() - run_wall_start).toSec();
      const double cpu = cpuSeconds() - run_cpu_start;
      const double simulated = (runner.now() - run_sim_start) * 1e-9;
      ROS_INFO("drum_sim: %.3f s of sim time in %.3f s of wall time (%.1fx real time), %.3f s of CPU time (%.1fx)",
               simulated, wall, wall > 0 ? simulated / wall : 0.0, cpu, cpu > 0 ? simulated / cpu : 0.0);
      last_paused_clock = ros::WallTime::now();
      if (exit_when_done)
      {
        ros::WallDuration(exit_delay).sleep();  // let the last messages reach their subscribers
        break;
      }
    }
  }
  return 0;
}
