// PlannerNode: the strike planner's ROS glue, behind both the stand-alone drum_planner and the nodelet
// drum_motion/PlannerNodelet; it only wires parameters, topics and a service to the ROS-free
// drum_motion::StrikePlanner.
//
// Reads robot_description, kit_description, ready_pose/<joint>, joint_limits/<joint>/max_acceleration
// (drum_description's loader checks them) and its private parameters (config/planner.yaml). Publishes
// the latched drum_msgs/Score on /drum/score and the latched trajectory of both arms on
// /drum_sim/joint_trajectory, stamped at the (paused) sim time T read from /clock; every Beat is stamped
// T + its tab time.
// Latched because the simulator's /clock can reach the planner before the simulator's subscription
// to the trajectory is connected: a plain publisher lost the trial now and then (and counting
// subscribers does not help: rosbag record subscribes to the trajectory too).
//   ~tab FILE   (the stand-alone node) play that tab once at start-up, as soon as the simulator's /clock
//               arrives; a bad or infeasible tab is printed and the node exits 1 before publishing anything.
//   ~play       drum_msgs/PlayTab service: plan and publish a tab given as text (trial after trial), stamped at the
//               request's start when it is set (the trial pipeline knows the time the simulator paused at: waiting
//               for its next paused /clock, at 100 Hz of wall time, took 6 ms a trial).
//   ~prepare    drum_msgs/PlayTab service: plan a tab ahead of its ~play (the trial pipeline's next trial, while the
//               simulator runs this one) and keep the plan; its answer's start is unset. The last few plans (and
//               refusals) are kept by tab text, so a ~play of a tab being prepared waits for that plan.
#include "drum_motion/planner_node.h"
#include "drum_description/description.h"
#include "drum_description/ros_parameters.h"
#include "drum_motion/plan_check.h"
#include "drum_motion/strike_planner.h"
#include "drum_msgs/PlayTab.h"
#include "drum_msgs/Score.h"

#include <ros/callback_queue.h>
#include <ros/package.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <trajectory_msgs/JointTrajectory.h>

#include <cmath>
#include <cstdio>
#include <ctime>
#include <deque>
#include <future>
#include <memory>
#include <mutex>
#include <optional>

namespace drum_motion
{

using drum_tabs::parseTab;
using drum_tabs::Tab;
using drum_tabs::TabBeat;

namespace
{
double threadCpuSeconds()
{
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec + t.tv_nsec * 1e-9;
}
}  // namespace

class PlannerNode::Impl
{
public:
  Impl(const ros::NodeHandle& node, const ros::NodeHandle& private_node) : node_(node), private_(private_node)
  {
    const drum_description::Parameters global = drum_description::readParameters(
        node_, { "robot_description", "kit_description", "ready_pose", "joint_limits" });
    const drum_description::Description description = drum_description::loadDescription(global);
    const auto model = std::make_shared<const DrummerModel>(description.urdf, description.urdf_source, description.kit,
                                                            description.ready_pose, description.max_acceleration);

    const drum_description::Parameters own = drum_description::readAllParameters(private_);
    PlannerParams params;
    for (const std::string& name : PlannerParams::names())
      if (own.has(name))
        params.set(name, own.number(name, 0.0, -INFINITY, INFINITY));
    std::string primitives = own.text("primitives", "");
    if (primitives.empty())
      primitives = ros::package::getPath("drum_motion") + "/config/primitives.yaml";
    wait_timeout_ = own.number("wait_timeout", 30.0, 0.0, INFINITY);
    planner_ = std::make_unique<StrikePlanner>(model, MotionPrimitives::fromFile(primitives), params);

    score_pub_ = node_.advertise<drum_msgs::Score>("/drum/score", 1, true);
    trajectory_pub_ = node_.advertise<trajectory_msgs::JointTrajectory>("/drum_sim/joint_trajectory", 1, true);
    service_ = private_.advertiseService("play", &Impl::play, this);
    prepare_service_ = private_.advertiseService("prepare", &Impl::prepare, this);
  }

  // Plans (or takes the kept plan), then publishes at the simulator's paused time: `start` when it is given, else
  // the next /clock's. Throws what the parser or planner says.
  std::pair<ros::Time, double> playText(const std::string& text, const std::string& source, const ros::Time& given)
  {
    const ros::WallTime began = ros::WallTime::now();
    const auto [planned, fresh] = planOf(text, source);
    const std::string how = fresh ? planned->how : "planned ahead";
    const double planned_ms = (ros::WallTime::now() - began).toSec() * 1e3;
    std::lock_guard<std::mutex> lock(publishing_);
    const ros::Time start = given.isZero() ? currentTime() : given;
    score_pub_.publish(scoreOf(planned->tab, start));
    trajectory_pub_.publish(trajectoryOf(planned->plan, start));
    ROS_INFO("drum_planner: playing %s (%zu beats, %.3f s) from %.3f s; %s, published %.0f ms later", source.c_str(),
             planned->tab.beats.size(), planned->plan.duration, start.toSec(), how.c_str(),
             (ros::WallTime::now() - began).toSec() * 1e3 - planned_ms);
    return { start, planned->plan.duration };
  }

  // Plans ahead (~prepare); returns the plan's duration, or throws the refusal it keeps.
  double prepareText(const std::string& text, const std::string& source)
  {
    const auto [planned, fresh] = planOf(text, source);
    if (fresh)
      ROS_INFO("drum_planner: %s (%zu beats, %.3f s) %s, ahead of its ~play", source.c_str(), planned->tab.beats.size(),
               planned->plan.duration, planned->how.c_str());
    return planned->plan.duration;
  }

private:
  struct Planned
  {
    Tab tab;
    StrikePlan plan;
    std::string how;  // "planned in N ms (M ms of CPU)"
  };
  using PlanFuture = std::shared_future<std::shared_ptr<const Planned>>;
  static constexpr std::size_t kKeptPlans = 4;

  // The plan of `text`: a kept one (or the one being worked out for it, waited for), else planned now and kept;
  // true when planned by this call. Throws what the parser or planner says, for a kept refusal too.
  std::pair<std::shared_ptr<const Planned>, bool> planOf(const std::string& text, const std::string& source)
  {
    std::promise<std::shared_ptr<const Planned>> promise;
    std::optional<PlanFuture> kept;
    {
      std::lock_guard<std::mutex> lock(kept_mutex_);
      for (const auto& [kept_text, future] : kept_)
        if (kept_text == text)
        {
          kept = future;
          break;
        }
      if (!kept)
      {
        kept_.emplace_back(text, promise.get_future().share());
        if (kept_.size() > kKeptPlans)
          kept_.pop_front();
      }
    }
    if (kept)
      return { kept->get(), false };
    try
    {
      // One plan at a time: the planner is not safe to call from two threads (see StrikePlanner::plan).
      const std::lock_guard<std::mutex> planning(planning_);
      const ros::WallTime began = ros::WallTime::now();
      const double began_cpu = threadCpuSeconds();
      auto planned = std::make_shared<Planned>();
      planned->tab = parseTab(text, source, planner_->model().kit());
      planned->plan = checkedPlan(*planner_, planned->tab);
      char how[80];
      std::snprintf(how, sizeof how, "planned in %.0f ms (%.0f ms of CPU)",
                    (ros::WallTime::now() - began).toSec() * 1e3, (threadCpuSeconds() - began_cpu) * 1e3);
      planned->how = how;
      promise.set_value(planned);
      return { planned, true };
    }
    catch (...)
    {
      promise.set_exception(std::current_exception());
      throw;
    }
  }

  bool play(drum_msgs::PlayTab::Request& request, drum_msgs::PlayTab::Response& response)
  {
    try
    {
      const auto [start, duration] =
          playText(request.tab_text, request.source.empty() ? "tab" : request.source, request.start);
      response.ok = true;
      response.start = start;
      response.duration = duration;
      response.message = "playing " + request.source;
    }
    catch (const std::exception& e)
    {
      response.ok = false;
      response.message = e.what();
      ROS_WARN("drum_planner: %s", e.what());
    }
    return true;
  }

  bool prepare(drum_msgs::PlayTab::Request& request, drum_msgs::PlayTab::Response& response)
  {
    const std::string source = request.source.empty() ? "tab" : request.source;
    try
    {
      response.duration = prepareText(request.tab_text, source);
      response.ok = true;
      response.message = "planned " + source;
    }
    catch (const std::exception& e)
    {
      response.ok = false;
      response.message = e.what();
    }
    return true;
  }

  // The sim time now: with /use_sim_time, the next /clock (the simulator holds it still while it waits
  // for a trajectory, and may sit at 0, which ros::Time::isValid would not accept). The wait is in wall
  // time: ros::topic::waitForMessage counts its timeout in sim time, which stands still. The subscription lasts:
  // one per call cost two calls to the master and a new connection a trial.
  ros::Time currentTime()
  {
    if (!ros::Time::isSimTime())
      return ros::Time::now();
    if (!clock_sub_)
    {
      ros::NodeHandle handle(node_);
      handle.setCallbackQueue(&clock_queue_);
      clock_sub_ = handle.subscribe<rosgraph_msgs::Clock>(
          "/clock", 1, [this](const rosgraph_msgs::ClockConstPtr& c) { clock_ = c; });
    }
    clock_queue_.callAvailable();  // the ticks from before this call: the simulator may have moved on since
    clock_.reset();
    const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(wait_timeout_);
    while (!clock_)
    {
      if (!ros::ok() || ros::WallTime::now() > deadline)
        throw std::runtime_error("no /clock within " + std::to_string(wait_timeout_) +
                                 " s of wall time (is drum_sim running?)");
      clock_queue_.callAvailable(ros::WallDuration(0.01));
    }
    return clock_->clock;
  }

  static drum_msgs::Score scoreOf(const Tab& tab, const ros::Time& start)
  {
    drum_msgs::Score score;
    score.header.stamp = start;
    score.title = tab.title;
    for (const TabBeat& b : tab.beats)
    {
      drum_msgs::Beat beat;
      beat.stamp = start + ros::Duration(b.time);
      beat.drum = b.drum;
      beat.stick = b.stick;
      beat.velocity = b.velocity;
      score.beats.push_back(beat);
    }
    return score;
  }

  trajectory_msgs::JointTrajectory trajectoryOf(const StrikePlan& plan, const ros::Time& start) const
  {
    trajectory_msgs::JointTrajectory msg;
    msg.header.stamp = start;
    msg.joint_names = plan.jointNames();
    for (const TrajectorySample& s : plan.sample(planner_->params().sample_period))
    {
      trajectory_msgs::JointTrajectoryPoint point;
      point.positions = s.q;
      point.velocities = s.qd;
      point.accelerations = s.qdd;
      point.time_from_start = ros::Duration(s.t);
      msg.points.push_back(std::move(point));
    }
    return msg;
  }

  ros::NodeHandle node_, private_;
  std::unique_ptr<StrikePlanner> planner_;
  ros::Publisher score_pub_, trajectory_pub_;
  ros::ServiceServer service_, prepare_service_;
  double wait_timeout_ = 30.0;
  ros::CallbackQueue clock_queue_;  // before the subscription, which it outlives
  ros::Subscriber clock_sub_;
  rosgraph_msgs::ClockConstPtr clock_;
  std::mutex publishing_;
  std::mutex kept_mutex_, planning_;
  std::deque<std::pair<std::string, PlanFuture>> kept_;  // tab text -> its plan, the latest last
};

PlannerNode::PlannerNode(const ros::NodeHandle& node, const ros::NodeHandle& private_node)
  : impl_(std::make_unique<Impl>(node, private_node))
{
}

PlannerNode::~PlannerNode() = default;

std::pair<ros::Time, double> PlannerNode::playText(const std::string& text, const std::string& source,
                                                   const ros::Time& start)
{
  return impl_->playText(text, source, start);
}

double PlannerNode::prepareText(const std::string& text, const std::string& source)
{
  return impl_->prepareText(text, source);
}

}  // namespace drum_motion
