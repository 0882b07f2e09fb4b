// trial_pipeline: the whole trial pipeline in one process. It loads the recorder, the synth, the simulator and the
// planner as nodelets of one manager (drum_recording/TrialRecorderNodelet, drum_audio/SynthNodelet,
// drum_sim_ode/SimNodelet, drum_motion/PlannerNodelet, named /trial_recorder, /drum_synth, /drum_sim and
// /drum_planner, so their parameters and services are those of the stand-alone nodes), so every message passes
// between them as a shared pointer and only the bag serialises it. The parameters must be on the master first.
// It links the four nodelet classes and makes them itself: pluginlib would find them by reading every package's
// manifest under ROS_PACKAGE_PATH first (30-45 ms of CPU at each start, most of it in the kernel).
//
//   trial_pipeline --tab FILE --bag OUT [--timeout S]   one trial of FILE recorded to OUT, then exit
//                                                       (0 recorded, 1 failed, 3 the planner refused the tab)
//   trial_pipeline --serve [--timeout S]                trial after trial: says READY on stdout once loaded, then
//                                                       reads requests from stdin and answers each on stdout
//                                                       (ROS's own log lines go to stderr) until stdin ends
//   trial_pipeline --serve --master [--timeout S]       the same, with a ROS master of its own at ROS_MASTER_URI
//                                                       (127.0.0.1): says MASTER once it answers, and loads its
//                                                       nodelets when a LOAD line comes (the parameters set first)
//
// A request is one line, `PLAY<TAB>BAG<TAB>TABFILE<TAB>SOURCE`; its answer one line:
// `OK<TAB>START_NS<TAB>END_NS<TAB>MESSAGES`, `REJECTED<TAB>WHY` (the planner refused the tab; nothing was
// recorded) or `FAILED<TAB>WHY` (the trial did not finish, or the bag could not be closed complete).
// `PREPARE<TAB>TABFILE<TAB>SOURCE`, unanswered, hands the planner a later trial's tab (its ~prepare), so that it is
// planned while the simulator runs the trial before it, once every PLAY read before it is planned; requests are
// read as they come, and PLAYs wait their turn.
// --timeout: wall seconds a trial may take once its trajectory is published (default 120).
#include "drum_description/batch_scheduling.h"

#include <drum_audio/synth_nodelet.h>
#include <drum_motion/planner_nodelet.h>
#include <drum_recording/trial_recorder_nodelet.h>
#include <drum_sim_ode/sim_nodelet.h>

#include <console_bridge/console.h>
#include <drum_motion/planner_node.h>
#include <drum_msgs/TrialDone.h>
#include <drum_recording/ros_master.h>
#include <drum_recording/trial_recorder.h>
#include <nodelet/loader.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <boost/make_shared.hpp>

#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <tuple>
#include <utility>
#include <vector>

namespace
{

class TrialFailed : public std::runtime_error
{
public:
  TrialFailed(const std::string& why, bool rejected) : std::runtime_error(why), rejected(rejected) {}
  const bool rejected;  // the planner refused the tab: nothing was played
};

struct TrialResult
{
  ros::Time start, end;
  std::uint64_t messages = 0;
};

// Plays trials on the loaded nodelets: the recorder's start and stop around the planner's play, waiting for the
// simulator's trial_done in between. It calls the recorder and the planner directly, as their ~start, ~stop, ~play
// and ~prepare services would: a service call within the process still went through TCP and roscpp's threads, four
// thread wake-ups a call, three calls on the way from one trial to the next. The simulator's TrialDones come to a
// queue of the driver's own, called only from play(): in this process the simulator hands each one over as it
// publishes it, so at a play every trial before it (played from here or not) has told where the simulator paused,
// and the planner is given that time.
class TrialDriver
{
public:
  TrialDriver(ros::NodeHandle& nh, drum_recording::TrialRecorder& recorder, drum_motion::PlannerNode& planner,
              double timeout_s)
    : recorder_(recorder)
    , planner_(planner)
    , timeout_s_(timeout_s)
  {
    ros::NodeHandle done_nh(nh);
    done_nh.setCallbackQueue(&done_queue_);
    done_sub_ = done_nh.subscribe<drum_msgs::TrialDone>("/drum_sim/trial_done", 10, [this](const auto& msg) {
      done_ = msg;
      paused_at_ = msg->end;
    });
  }

  // Has the planner plan a tab before its turn (from a thread other than play's); a refusal comes again at its play.
  void prepare(const std::string& tab_text, const std::string& source)
  {
    try
    {
      planner_.prepareText(tab_text, source);
    }
    catch (const std::exception&)
    {
    }
  }

  // `planned` is called once the planner has the trial's plan (or has refused it).
  TrialResult play(const std::string& bag, const std::string& tab_text, const std::string& source,
                   const std::function<void()>& planned)
  {
    done_queue_.callAvailable();  // every TrialDone so far
    const drum_msgs::StartRecording::Response started = recorder_.start(bag);
    if (!started.ok)
      throw TrialFailed(started.message, false);
    done_.reset();
    try
    {
      planner_.playText(tab_text, source, paused_at_);  // unset before the first trial: the next /clock's time
    }
    catch (const std::exception& e)
    {
      planned();
      ROS_WARN("drum_planner: %s", e.what());
      closeBag(ros::Time(0), 0.0);
      throw TrialFailed(e.what(), true);
    }
    planned();
    const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(timeout_s_);
    while (!done_)
    {
      if (!ros::ok() || ros::WallTime::now() > deadline)
      {
        closeBag(ros::Time(0), 0.0);
        throw TrialFailed(
            source + ": the trial did not finish within " + std::to_string(timeout_s_) + " s of wall time", false);
      }
      done_queue_.callAvailable(ros::WallDuration(0.1));
    }
    const drum_msgs::TrialDone::ConstPtr done = done_;
    if (!done->ok)
    {
      closeBag(ros::Time(0), 0.0);
      throw TrialFailed(source + ": the simulator reports: " + done->message, false);
    }
    TrialResult result;
    result.start = done->start;
    result.end = done->end;
    result.messages = closeBag(done->end, 30.0);
    return result;
  }

private:
  std::uint64_t closeBag(const ros::Time& until, double timeout_s)
  {
    const drum_msgs::StopRecording::Response stopped = recorder_.stop(until, timeout_s);
    if (!stopped.ok && until != ros::Time(0))
      throw TrialFailed(stopped.message, false);
    return stopped.messages;
  }

  drum_recording::TrialRecorder& recorder_;
  drum_motion::PlannerNode& planner_;
  double timeout_s_;
  ros::CallbackQueue done_queue_;  // before the subscription, which it outlives
  ros::Subscriber done_sub_;
  drum_msgs::TrialDone::ConstPtr done_;  // the last TrialDone since this trial's start
  ros::Time paused_at_;                  // the last TrialDone's end: the simulator waits there for the next trial
};

std::string readFile(const std::string& path)
{
  std::ifstream in(path);
  if (!in)
    throw TrialFailed(path + ": cannot read the tab", true);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string oneLine(std::string text)
{
  for (char& c : text)
    if (c == '\n' || c == '\t')
      c = ' ';
  return text;
}

std::vector<std::string> fieldsOf(const std::string& line)
{
  std::vector<std::string> fields;
  std::stringstream in(line);
  for (std::string f; std::getline(in, f, '\t');)
    fields.push_back(f);
  return fields;
}

// Reads requests from stdin on a thread of its own: each PREPARE goes to the planner as it comes, while the main
// thread plays; PLAY lines queue for the main thread. A PREPARE read after a PLAY waits until that PLAY is planned:
// the worker sends a trial's PLAY and the next one's PREPARE together, and the planner, which plans one tab at a
// time, took the PREPARE first and kept the first trial of every worker waiting for a plan it did not need yet.
class RequestReader
{
public:
  explicit RequestReader(TrialDriver& driver) : driver_(driver), thread_([this] { read(); }) {}
  ~RequestReader()
  {
    if (thread_.joinable())
      thread_.detach();  // still blocked on stdin when ROS shuts down first; the process ends with it
  }

  // The next line that is not a PREPARE; nothing once stdin has ended. The caller calls planned() once for each line
  // it takes, once the line's plan is worked out (or the line is answered without one).
  std::optional<std::string> next()
  {
    std::unique_lock<std::mutex> lock(mutex_);
    while (lines_.empty() && !ended_ && ros::ok())
      arrived_.wait_for(lock, std::chrono::milliseconds(100));
    if (lines_.empty())
      return std::nullopt;
    std::string line = std::move(lines_.front());
    lines_.pop_front();
    return line;
  }

  void planned()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++lines_planned_;
    arrived_.notify_all();
  }

private:
  void read()
  {
    for (std::string line; std::getline(std::cin, line);)
    {
      const std::vector<std::string> fields = fieldsOf(line);
      if (fields.size() == 3 && fields[0] == "PREPARE")
      {
        {
          std::unique_lock<std::mutex> lock(mutex_);
          while (lines_planned_ < lines_read_ && ros::ok())
            arrived_.wait_for(lock, std::chrono::milliseconds(100));
        }
        try
        {
          driver_.prepare(readFile(fields[1]), fields[2]);
        }
        catch (const TrialFailed& e)
        {
          ROS_WARN("trial_pipeline: %s", e.what());
        }
        continue;
      }
      std::lock_guard<std::mutex> lock(mutex_);
      lines_.push_back(std::move(line));
      ++lines_read_;
      arrived_.notify_all();
    }
    std::lock_guard<std::mutex> lock(mutex_);
    ended_ = true;
    arrived_.notify_one();
  }

  TrialDriver& driver_;
  std::mutex mutex_;
  std::condition_variable arrived_;
  std::deque<std::string> lines_;
  std::uint64_t lines_read_ = 0, lines_planned_ = 0;  // lines other than PREPAREs
  bool ended_ = false;
  std::thread thread_;  // last: it starts once the rest is built
};

// Says READY on `answers`, then answers requests from stdin until stdin ends.
int serve(TrialDriver& driver, std::FILE* answers)
{
  std::fprintf(answers, "READY\n");
  std::fflush(answers);
  RequestReader requests(driver);
  while (ros::ok())
  {
    const std::optional<std::string> line = requests.next();
    if (!line)
      break;
    const std::vector<std::string> fields = fieldsOf(*line);
    if (line->empty() || fields.size() != 4 || fields[0] != "PLAY")
    {
      requests.planned();  // nothing to plan
      if (line->empty())
        continue;
      std::fprintf(answers,
                   "FAILED\tnot a request: '%s' (expected PLAY, BAG, TABFILE, SOURCE or PREPARE, TABFILE, SOURCE, "
                   "tab-separated)\n",
                   oneLine(*line).c_str());
      std::fflush(answers);
      continue;
    }
    bool planned = false;  // told once: by the driver once it has the plan, else after a failure before it
    const auto tellPlanned = [&] {
      if (!std::exchange(planned, true))
        requests.planned();
    };
    try
    {
      const TrialResult r = driver.play(fields[1], readFile(fields[2]), fields[3], tellPlanned);
      std::fprintf(answers, "OK\t%llu\t%llu\t%llu\n", static_cast<unsigned long long>(r.start.toNSec()),
                   static_cast<unsigned long long>(r.end.toNSec()), static_cast<unsigned long long>(r.messages));
    }
    catch (const TrialFailed& e)
    {
      std::fprintf(answers, "%s\t%s\n", e.rejected ? "REJECTED" : "FAILED", oneLine(e.what()).c_str());
    }
    tellPlanned();  // when it failed before its plan
    std::fflush(answers);
  }
  return 0;
}

// The master of `--master`, at ROS_MASTER_URI's port: says MASTER on `answers` once it answers, then waits for the
// LOAD line that says its parameters are set. Null (the reason on stderr) when it cannot serve or no LOAD comes.
std::unique_ptr<drum_recording::MasterServer> serveOwnMaster(std::FILE* answers)
{
  if (ros::master::getHost() != "127.0.0.1" && ros::master::getHost() != "localhost")
  {
    std::cerr << "trial_pipeline: --master serves on 127.0.0.1 only, and ROS_MASTER_URI is " << ros::master::getURI()
              << "\n";
    return nullptr;
  }
  std::unique_ptr<drum_recording::MasterServer> master;
  try
  {
    master = std::make_unique<drum_recording::MasterServer>(static_cast<int>(ros::master::getPort()));
  }
  catch (const std::runtime_error& e)
  {
    std::cerr << "trial_pipeline: " << e.what() << "\n";
    return nullptr;
  }
  std::fprintf(answers, "MASTER\n");
  std::fflush(answers);
  std::string line;
  if (!std::getline(std::cin, line) || line != "LOAD")
  {
    std::cerr << "trial_pipeline: expected LOAD on stdin once the parameters are set, not '" << line << "'\n";
    return nullptr;
  }
  return master;
}

int usage()
{
  std::cerr << "usage: trial_pipeline --tab FILE --bag OUT [--timeout S] | --serve [--master] [--timeout S]\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv)
{
  drum_description::scheduleAsBatchJob("trial_pipeline");
  ros::init(argc, argv, "drum_pipeline");
  std::string tab, bag;
  bool serving = false, own_master = false;
  double timeout_s = 120.0;
  for (int i = 1; i < argc; ++i)
  {
    const std::string arg = argv[i];
    if (arg == "--serve")
      serving = true;
    else if (arg == "--master")
      own_master = true;
    else if ((arg == "--tab" || arg == "--bag" || arg == "--timeout") && i + 1 < argc)
    {
      const std::string value = argv[++i];
      if (arg == "--tab")
        tab = value;
      else if (arg == "--bag")
        bag = value;
      else
        timeout_s = std::stod(value);
    }
    else
      return usage();
  }
  if (serving == !(tab.empty() && bag.empty()) || (!serving && (tab.empty() || bag.empty())) ||
      (own_master && !serving))
    return usage();
  // The answers keep stdout to themselves: every log line goes to stderr.
  std::FILE* answers = nullptr;
  if (serving)
  {
    answers = fdopen(dup(STDOUT_FILENO), "w");
    dup2(STDERR_FILENO, STDOUT_FILENO);
  }

  // Its own master: up before the node handle below registers anything. It is never stopped; the process ends with
  // it (finish below).
  std::unique_ptr<drum_recording::MasterServer> master;
  if (own_master && !(master = serveOwnMaster(answers)))
    return 2;

  // class_loader's debug lines, as the linked nodelet libraries register their classes.
  console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_WARN);
  ros::NodeHandle nh;

  // The nodelets in the order they are loaded: the recorder after the synth and the simulator, so that it finds
  // their topics published in this process and takes them in their own types (no serialisation on the way to it);
  // the planner last, so that its service stands for a pipeline that is complete. The simulator starts no trial
  // before its subscribers are connected (drum_sim's ~wait_for_subscribers).
  const auto recorder = boost::make_shared<drum_recording::TrialRecorderNodelet>();
  const auto planner = boost::make_shared<drum_motion::PlannerNodelet>();
  const std::vector<std::tuple<std::string, std::string, boost::shared_ptr<nodelet::Nodelet>>> nodelets = {
    { "drum_synth", "drum_audio/SynthNodelet", boost::make_shared<drum_audio::SynthNodelet>() },
    { "drum_sim", "drum_sim_ode/SimNodelet", boost::make_shared<drum_sim_ode::SimNodelet>() },
    { "trial_recorder", "drum_recording/TrialRecorderNodelet", recorder },
    { "drum_planner", "drum_motion/PlannerNodelet", planner },
  };
  // The loader makes each by its type (its name in nodelet_plugins.xml) from those; no ROS API of its own, as with
  // Loader(false).
  nodelet::Loader loader{ boost::function<boost::shared_ptr<nodelet::Nodelet>(const std::string&)>(
      [&nodelets](const std::string& type) {
        for (const auto& [name, made_type, nodelet] : nodelets)
          if (made_type == type)
            return nodelet;
        throw std::invalid_argument("trial_pipeline holds no nodelet " + type);
      }) };
  // The process ends at once, its nodelets as they are: no bag is open by then, as the driver closes every trial's,
  // a failed one's too. Unloading them first, to join their threads, took 12-16 ms at every exit. ros::shutdown()
  // would unregister the node at its master, which is the worker's (or record.sh's) own and stops right after; it
  // waits out the 0.1 s timeouts of roscpp's threads (its XML-RPC server holds its lock through one), 0.15-0.3 s at
  // every exit, with every worker's exit on the dataset's wall clock. Left to the destructors, the nodelets would go
  // after ROS's own singletons and abort the exit.
  const auto finish = [](int code) -> int {
    std::fflush(nullptr);
    std::_Exit(code);
  };
  for (const auto& [name, type, nodelet] : nodelets)
    if (!loader.load(ros::names::resolve(name), type, {}, {}))
    {
      ROS_FATAL("trial_pipeline: the nodelet %s (%s) did not load; its error is above", name.c_str(), type.c_str());
      return finish(1);
    }
  int code = 0;
  {
    TrialDriver driver(nh, recorder->node(), planner->node(), timeout_s);
    if (serving)
      code = serve(driver, answers);
    else
      try
      {
        const TrialResult r = driver.play(bag, readFile(tab), tab, [] {});
        ROS_INFO("trial_pipeline: %s recorded to %s (%.3f s to %.3f s of sim time, %llu messages)", tab.c_str(),
                 bag.c_str(), r.start.toSec(), r.end.toSec(), static_cast<unsigned long long>(r.messages));
      }
      catch (const TrialFailed& e)
      {
        ROS_FATAL("trial_pipeline: %s", e.what());
        code = e.rejected ? 3 : 1;
      }
  }
  return finish(code);
}
