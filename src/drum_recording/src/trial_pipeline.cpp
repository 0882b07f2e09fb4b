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
//
// A request is one line, `PLAY<TAB>BAG<TAB>TABFILE<TAB>SOURCE`; its answer one line:
// `OK<TAB>START_NS<TAB>END_NS<TAB>MESSAGES`, `REJECTED<TAB>WHY` (the planner refused the tab; nothing was
// recorded) or `FAILED<TAB>WHY` (the trial did not finish, or the bag could not be closed complete).
// `PREPARE<TAB>TABFILE<TAB>SOURCE`, unanswered, hands the planner a later trial's tab at once (its ~prepare), so
// that it is planned while the simulator runs the trial before it; requests are read as they come, and PLAYs
// wait their turn.
// --timeout: wall seconds a trial may take once its trajectory is published (default 120).
#include "drum_description/batch_scheduling.h"

#include <drum_audio/synth_nodelet.h>
#include <drum_motion/planner_nodelet.h>
#include <drum_recording/trial_recorder_nodelet.h>
#include <drum_sim_ode/sim_nodelet.h>

#include <console_bridge/console.h>
#include <drum_msgs/PlayTab.h>
#include <drum_msgs/StartRecording.h>
#include <drum_msgs/StopRecording.h>
#include <drum_msgs/TrialDone.h>
#include <nodelet/loader.h>
#include <ros/ros.h>
#include <boost/make_shared.hpp>

#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <fstream>
#include <iostream>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace
{

// The nodelets in the order they are loaded: the recorder after the synth and the simulator, so that it finds their
// topics published in this process and takes them in their own types (no serialisation on the way to it); the
// planner last, so that its service stands for a pipeline that is complete. The simulator starts no trial before its
// subscribers are connected (drum_sim's ~wait_for_subscribers).
struct PipelineNodelet
{
  std::string name, type;  // type: its name in nodelet_plugins.xml
  boost::shared_ptr<nodelet::Nodelet> (*make)();
};

template <class T>
boost::shared_ptr<nodelet::Nodelet> make()
{
  return boost::make_shared<T>();
}

const std::vector<PipelineNodelet> kNodelets = {
  { "drum_synth", "drum_audio/SynthNodelet", &make<drum_audio::SynthNodelet> },
  { "drum_sim", "drum_sim_ode/SimNodelet", &make<drum_sim_ode::SimNodelet> },
  { "trial_recorder", "drum_recording/TrialRecorderNodelet", &make<drum_recording::TrialRecorderNodelet> },
  { "drum_planner", "drum_motion/PlannerNodelet", &make<drum_motion::PlannerNodelet> },
};

boost::shared_ptr<nodelet::Nodelet> makeNodelet(const std::string& type)
{
  for (const PipelineNodelet& n : kNodelets)
    if (n.type == type)
      return n.make();
  throw std::invalid_argument("trial_pipeline holds no nodelet " + type);
}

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

// Plays trials on the loaded nodelets through their own services: the recorder's ~start and ~stop around the
// planner's ~play, waiting for the simulator's trial_done in between.
class TrialDriver
{
public:
  TrialDriver(ros::NodeHandle& nh, double timeout_s) : timeout_s_(timeout_s)
  {
    done_sub_ = nh.subscribe<drum_msgs::TrialDone>("/drum_sim/trial_done", 10, [this](const auto& msg) {
      std::lock_guard<std::mutex> lock(mutex_);
      done_ = msg;
      changed_.notify_all();
    });
    // Persistent: a call then costs no look-up at the master and no new connection (three calls a trial).
    start_ = nh.serviceClient<drum_msgs::StartRecording>("/trial_recorder/start", true);
    stop_ = nh.serviceClient<drum_msgs::StopRecording>("/trial_recorder/stop", true);
    play_ = nh.serviceClient<drum_msgs::PlayTab>("/drum_planner/play", true);
    prepare_ = nh.serviceClient<drum_msgs::PlayTab>("/drum_planner/prepare", true);
  }

  // Has the planner plan a tab before its turn (from a thread other than play's); a refusal comes again at its play.
  void prepare(const std::string& tab_text, const std::string& source)
  {
    drum_msgs::PlayTab prepare;
    prepare.request.tab_text = tab_text;
    prepare.request.source = source;
    if (!prepare_.call(prepare))
      ROS_WARN("trial_pipeline: the planner's ~prepare failed for %s; it is planned at its turn", source.c_str());
  }

  TrialResult play(const std::string& bag, const std::string& tab_text, const std::string& source)
  {
    drum_msgs::StartRecording start;
    start.request.path = bag;
    if (!start_.call(start) || !start.response.ok)
      throw TrialFailed(start.response.message.empty() ? "the recorder's ~start failed" : start.response.message,
                        false);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      done_.reset();
    }
    drum_msgs::PlayTab play;
    play.request.tab_text = tab_text;
    play.request.source = source;
    const bool called = play_.call(play);
    if (!called || !play.response.ok)
    {
      closeBag(ros::Time(0), 0.0);
      throw TrialFailed(called ? play.response.message : "the planner's ~play service failed", called);
    }
    drum_msgs::TrialDone::ConstPtr done;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      if (!changed_.wait_for(lock, std::chrono::duration<double>(timeout_s_), [this] { return done_ != nullptr; }))
      {
        lock.unlock();
        closeBag(ros::Time(0), 0.0);
        throw TrialFailed(
            source + ": the trial did not finish within " + std::to_string(timeout_s_) + " s of wall time", false);
      }
      done = done_;
    }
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
    drum_msgs::StopRecording stop;
    stop.request.until = until;
    stop.request.timeout = timeout_s;
    if (!stop_.call(stop))
      throw TrialFailed("the recorder's ~stop failed", false);
    if (!stop.response.ok && until != ros::Time(0))
      throw TrialFailed(stop.response.message, false);
    return stop.response.messages;
  }

  double timeout_s_;
  ros::Subscriber done_sub_;
  ros::ServiceClient start_, stop_, play_, prepare_;
  std::mutex mutex_;
  std::condition_variable changed_;
  drum_msgs::TrialDone::ConstPtr done_;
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
// thread plays; PLAY lines queue for the main thread.
class RequestReader
{
public:
  explicit RequestReader(TrialDriver& driver) : driver_(driver), thread_([this] { read(); }) {}
  ~RequestReader()
  {
    if (thread_.joinable())
      thread_.detach();  // still blocked on stdin when ROS shuts down first; the process ends with it
  }

  // The next line that is not a PREPARE; nothing once stdin has ended.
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

private:
  void read()
  {
    for (std::string line; std::getline(std::cin, line);)
    {
      const std::vector<std::string> fields = fieldsOf(line);
      if (fields.size() == 3 && fields[0] == "PREPARE")
      {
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
      arrived_.notify_one();
    }
    std::lock_guard<std::mutex> lock(mutex_);
    ended_ = true;
    arrived_.notify_one();
  }

  TrialDriver& driver_;
  std::mutex mutex_;
  std::condition_variable arrived_;
  std::deque<std::string> lines_;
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
    if (line->empty())
      continue;
    const std::vector<std::string> fields = fieldsOf(*line);
    if (fields.size() != 4 || fields[0] != "PLAY")
    {
      std::fprintf(answers,
                   "FAILED\tnot a request: '%s' (expected PLAY, BAG, TABFILE, SOURCE or PREPARE, TABFILE, SOURCE, "
                   "tab-separated)\n",
                   oneLine(*line).c_str());
      std::fflush(answers);
      continue;
    }
    try
    {
      const TrialResult r = driver.play(fields[1], readFile(fields[2]), fields[3]);
      std::fprintf(answers, "OK\t%llu\t%llu\t%llu\n", static_cast<unsigned long long>(r.start.toNSec()),
                   static_cast<unsigned long long>(r.end.toNSec()), static_cast<unsigned long long>(r.messages));
    }
    catch (const TrialFailed& e)
    {
      std::fprintf(answers, "%s\t%s\n", e.rejected ? "REJECTED" : "FAILED", oneLine(e.what()).c_str());
    }
    std::fflush(answers);
  }
  return 0;
}

int usage()
{
  std::cerr << "usage: trial_pipeline --tab FILE --bag OUT [--timeout S] | --serve [--timeout S]\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv)
{
  drum_description::scheduleAsBatchJob("trial_pipeline");
  ros::init(argc, argv, "drum_pipeline");
  std::string tab, bag;
  bool serving = false;
  double timeout_s = 120.0;
  for (int i = 1; i < argc; ++i)
  {
    const std::string arg = argv[i];
    if (arg == "--serve")
      serving = true;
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
  if (serving == !(tab.empty() && bag.empty()) || (!serving && (tab.empty() || bag.empty())))
    return usage();
  // The answers keep stdout to themselves: every log line goes to stderr.
  std::FILE* answers = nullptr;
  if (serving)
  {
    answers = fdopen(dup(STDOUT_FILENO), "w");
    dup2(STDERR_FILENO, STDOUT_FILENO);
  }

  console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_WARN);  // class_loader's debug lines at unload
  ros::NodeHandle nh;
  ros::AsyncSpinner spinner(1);  // the driver's trial_done and service replies
  spinner.start();
  // No ROS API of its own, as with Loader(false).
  nodelet::Loader loader{ boost::function<boost::shared_ptr<nodelet::Nodelet>(const std::string&)>(&makeNodelet) };
  // The nodelets unloaded, the simulator's thread first (their bags are closed by then), the process ends at once.
  // ros::shutdown() would unregister the node at its master, which is the worker's (or record.sh's) own and stops
  // right after; it waits out the 0.1 s timeouts of roscpp's threads (its XML-RPC server holds its lock through one),
  // 0.15-0.3 s at every exit, with every worker's exit on the dataset's wall clock. Left to the destructors, the
  // nodelets would go after ROS's own singletons and abort the exit.
  const auto finish = [&](int code) -> int {
    loader.clear();
    std::fflush(nullptr);
    std::_Exit(code);
  };
  for (const PipelineNodelet& n : kNodelets)
    if (!loader.load(ros::names::resolve(n.name), n.type, {}, {}))
    {
      ROS_FATAL("trial_pipeline: the nodelet %s (%s) did not load; its error is above", n.name.c_str(), n.type.c_str());
      return finish(1);
    }
  int code = 0;
  {
    TrialDriver driver(nh, timeout_s);
    if (serving)
      code = serve(driver, answers);
    else
      try
      {
        const TrialResult r = driver.play(bag, readFile(tab), tab);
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
