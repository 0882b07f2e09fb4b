// SimNode: the simulator's ROS glue, shared by the stand-alone drum_sim and the nodelet drum_sim_ode/SimNodelet.
// Reads parameters (readSimNodeParams and the description loader, both ROS-free), builds the ROS-free Simulation,
// HeadCameraRenderer and TrialRunner, and wires them to topics; everything about physics, time and the trial
// protocol lives in the library. Parameters are documented in config/sim.yaml.
#include "drum_sim_ode/sim_node.h"
#include "drum_description/description.h"
#include "drum_description/ros_connections.h"
#include "drum_description/ros_parameters.h"
#include "drum_sim_ode/head_camera_renderer.h"
#include "drum_sim_ode/sim_node_params.h"
#include "drum_sim_ode/simulation.h"
#include "drum_sim_ode/trial_runner.h"

#include <drum_msgs/DrumHits.h>
#include <drum_msgs/TrialDone.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <tf2_msgs/TFMessage.h>
#include <trajectory_msgs/JointTrajectory.h>

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <map>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace
{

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

// Publishes what the TrialRunner hands out. Every message is a new shared pointer that is never touched
// again, so that a subscriber in the same process (a nodelet) takes it without a copy or a serialisation.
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

    joint_names_ = sim.jointNames();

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
    const auto c = boost::make_shared<rosgraph_msgs::Clock>();
    c->clock = rosTime(t);
    clock_pub_.publish(c);
  }

  void publishJointState(int64_t t, const drum_sim_ode::Simulation& sim) override
  {
    const auto msg = boost::make_shared<sensor_msgs::JointState>();
    msg->header.stamp = rosTime(t);
    msg->name = joint_names_;
    msg->position = sim.positions();
    msg->velocity = sim.velocities();
    msg->effort = sim.efforts();
    joint_pub_.publish(msg);
  }

  void publishTf(int64_t t, const drum_sim_ode::Simulation& sim) override
  {
    const ros::Time stamp = rosTime(t);
    const auto msg = boost::make_shared<tf2_msgs::TFMessage>(tf_msg_);
    for (std::size_t j = 0; j < msg->transforms.size(); ++j)
    {
      msg->transforms[j].header.stamp = stamp;
      msg->transforms[j].transform = toTransform(sim.world().jointTransform(static_cast<int>(j), sim.positions()[j]));
    }
    tf_pub_.publish(msg);
  }

  void publishCamera(int64_t t, const drum_sim_ode::Simulation& sim) override
  {
    if (!camera_)
      return;
    const auto image = boost::make_shared<sensor_msgs::Image>(image_msg_);
    const auto info = boost::make_shared<sensor_msgs::CameraInfo>(info_msg_);
    camera_->render(sim.world(), image->data);
    image->header.stamp = rosTime(t);
    info->header.stamp = image->header.stamp;
    image_pub_.publish(image);
    info_pub_.publish(info);
  }

  void publishHits(const drum_sim_ode::HitsWindow& w) override
  {
    const auto msg = boost::make_shared<drum_msgs::DrumHits>();
    msg->header.stamp = rosTime(w.end_ns);
    msg->window_start = rosTime(w.start_ns);
    msg->window_end = rosTime(w.end_ns);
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
      msg->hits.push_back(hit);
    }
    hits_pub_.publish(msg);
  }

  void publishTrialDone(const drum_sim_ode::TrialReport& r) override
  {
    const auto msg = boost::make_shared<drum_msgs::TrialDone>();
    msg->header.stamp = rosTime(r.end_ns);
    msg->trial = r.trial;
    msg->start = rosTime(r.start_ns);
    msg->end = rosTime(r.end_ns);
    msg->hits = r.hits;
    msg->ok = r.ok;
    msg->message = r.message;
    done_pub_.publish(msg);
    if (r.ok)
      ROS_INFO("trial %u done: %.3f s to %.3f s of sim time, %u hits", r.trial, r.start_ns * 1e-9, r.end_ns * 1e-9,
               r.hits);
  }

  // The publisher of a topic this node advertises, for wait_for_subscribers.
  const ros::Publisher* publisher(const std::string& topic) const
  {
    for (const ros::Publisher* p :
         { &clock_pub_, &joint_pub_, &tf_pub_, &tf_static_pub_, &hits_pub_, &done_pub_, &image_pub_, &info_pub_ })
      if (*p && p->getTopic() == topic)
        return p;
    return nullptr;
  }

private:
  drum_sim_ode::HeadCameraRenderer* camera_;
  ros::Publisher clock_pub_, joint_pub_, tf_pub_, tf_static_pub_, hits_pub_, done_pub_, image_pub_, info_pub_;
  std::vector<std::string> joint_names_;
  // What every message of its topic starts from (frames, sizes, intrinsics).
  tf2_msgs::TFMessage tf_msg_;
  sensor_msgs::Image image_msg_;
  sensor_msgs::CameraInfo info_msg_;
};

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

namespace drum_sim_ode
{

// The node: the simulator, its camera and trial runner, their publishers and the trajectory subscriber, and
// the stepping loop. The constructor throws what is wrong with the parameters or the description.
struct SimNode::Impl
{
  Impl(const ros::NodeHandle& node, const ros::NodeHandle& private_node)
    : node_(node)
    , private_(private_node)
    , params_(drum_sim_ode::readSimNodeParams(drum_description::readAllParameters(private_)))
  {
    // Its own queue: the stepping loop takes the trajectories between steps, in a node as in a nodelet.
    node_.setCallbackQueue(&queue_);
    const drum_description::Description description = drum_description::loadDescription(
        drum_description::readParameters(node_, { "robot_description", "kit_description", "ready_pose" }), false);
    sim_ = std::make_unique<drum_sim_ode::Simulation>(description.urdf, description.kit, description.ready_pose,
                                                      params_.simulation, description.urdf_source);
    if (params_.camera_enabled)
      camera_ = std::make_unique<drum_sim_ode::HeadCameraRenderer>(sim_->world(), params_.camera);
    outputs_ = std::make_unique<RosOutputs>(node_, *sim_, camera_.get());
    runner_ = std::make_unique<drum_sim_ode::TrialRunner>(*sim_, params_.runner, *outputs_);
    for (const std::string& topic : params_.wait_for_subscribers)
    {
      const ros::Publisher* p = outputs_->publisher(node_.resolveName(topic));
      if (!p)
        throw drum_description::ParameterError(waitForSubscribers() + " names '" + topic +
                                               "', which is not a topic this node publishes");
      waited_.push_back(p);
    }
    for (const std::string& node : params_.wait_for_nodes)
      wait_for_nodes_.push_back(ros::names::resolve(node));
    spin_every_ = std::max<int64_t>(1, 10000000 / params_.simulation.step_ns);
    subscriber_ =
        node_.subscribe<trajectory_msgs::JointTrajectory>("/drum_sim/joint_trajectory", 10, &Impl::onTrajectory, this);
    ROS_INFO("drum_sim: %zu joints, %zu drums, physics step %.4f s, paused at %.3f s; waiting for a trajectory on %s",
             sim_->jointNames().size(), sim_->world().drums().size(), params_.simulation.step_ns * 1e-9,
             runner_->now() * 1e-9, subscriber_.getTopic().c_str());
  }

  void run(const std::atomic<bool>& stop)
  {
    while (ros::ok() && !stop)
    {
      if (runner_->state() != drum_sim_ode::TrialRunner::State::Running)
      {
        waitForTrial();
        continue;
      }
      if (stepRunning() && params_.exit_when_done)
      {
        ros::WallDuration(params_.exit_delay).sleep();  // let the last messages reach their subscribers
        break;
      }
    }
  }

  std::string waitForSubscribers() const { return "parameter " + private_.resolveName("wait_for_subscribers"); }

  void onTrajectory(const trajectory_msgs::JointTrajectory::ConstPtr& msg)
  {
    const std::string reason = runner_->submit(fromMessage(*msg), static_cast<int64_t>(msg->header.stamp.toNSec()));
    if (!reason.empty())
      ROS_ERROR("drum_sim: trajectory rejected: %s", reason.c_str());
    else
      ROS_INFO("drum_sim: trajectory of %zu points accepted; trial %u runs from %.3f s to %.3f s of sim time",
               msg->points.size(), runner_->trialsStarted(), sim_->trajectoryStartNs() * 1e-9,
               runner_->trialEndNs() * 1e-9);
  }

  // Paused: takes trajectories, starts a submitted trial once its subscribers are connected, keeps /clock going.
  void waitForTrial()
  {
    if (runner_->state() == drum_sim_ode::TrialRunner::State::Ready)
    {
      const ros::WallTime wall = ros::WallTime::now();
      if (wall - last_connection_check_ >= ros::WallDuration(0.02))  // each check asks the master
      {
        last_connection_check_ = wall;
        if (drum_description::everySubscriberConnected(waited_, wait_for_nodes_))
        {
          runner_->start();
          run_wall_start_ = ros::WallTime::now();
          run_cpu_start_ = cpuSeconds();
          run_sim_start_ = runner_->now();
          return;
        }
      }
      ROS_INFO_THROTTLE(5.0, "drum_sim: waiting for subscribers of every topic in %s", waitForSubscribers().c_str());
    }
    const ros::WallTime now = ros::WallTime::now();
    if (now - last_paused_clock_ >= ros::WallDuration(1.0 / params_.paused_clock_rate))
    {
      outputs_->publishClock(runner_->now());  // late joiners learn the time
      last_paused_clock_ = now;
    }
    // A trajectory is taken as it comes; a sleep of 1 ms before each look kept each trial waiting 2 ms (the median
    // in 72-trial datasets, from the planner's publish to the trajectory's acceptance).
    queue_.callAvailable(ros::WallDuration(0.001));
  }

  // One physics step of the running trial, paced by real_time_factor; true when it ended the trial.
  bool stepRunning()
  {
    const bool done = runner_->step();
    if (++steps_since_spin_ >= spin_every_)
    {
      steps_since_spin_ = 0;
      queue_.callAvailable();  // a trajectory now is rejected (and says so); it changes nothing of this trial
    }
    if (params_.real_time_factor > 0.0)
    {
      const ros::WallTime due =
          run_wall_start_ + ros::WallDuration((runner_->now() - run_sim_start_) * 1e-9 / params_.real_time_factor);
      const ros::WallTime now = ros::WallTime::now();
      if (due > now)
        (due - now).sleep();
    }
    if (done)
    {
      const double wall = (ros::WallTime::now() - run_wall_start_).toSec();
      const double cpu = cpuSeconds() - run_cpu_start_;
      const double simulated = (runner_->now() - run_sim_start_) * 1e-9;
      ROS_INFO("drum_sim: %.3f s of sim time in %.3f s of wall time (%.1fx real time), %.3f s of CPU time (%.1fx)",
               simulated, wall, wall > 0 ? simulated / wall : 0.0, cpu, cpu > 0 ? simulated / cpu : 0.0);
      last_paused_clock_ = ros::WallTime::now();
    }
    return done;
  }

  ros::NodeHandle node_, private_;
  ros::CallbackQueue queue_;
  drum_sim_ode::SimNodeParams params_;
  std::unique_ptr<drum_sim_ode::Simulation> sim_;
  std::unique_ptr<drum_sim_ode::HeadCameraRenderer> camera_;
  std::unique_ptr<RosOutputs> outputs_;
  std::unique_ptr<drum_sim_ode::TrialRunner> runner_;
  std::vector<const ros::Publisher*> waited_;
  std::vector<std::string> wait_for_nodes_;
  ros::Subscriber subscriber_;
  ros::WallTime last_paused_clock_, last_connection_check_, run_wall_start_;
  double run_cpu_start_ = 0.0;
  int64_t run_sim_start_ = 0;
  int64_t spin_every_ = 1;  // steps between two spins while running: every 10 ms of sim time
  int64_t steps_since_spin_ = 0;
};

SimNode::SimNode(const ros::NodeHandle& node, const ros::NodeHandle& private_node)
  : impl_(std::make_unique<Impl>(node, private_node))
{
}

SimNode::~SimNode() = default;

void SimNode::run(const std::atomic<bool>& stop)
{
  impl_->run(stop);
}

}  // namespace drum_sim_ode
