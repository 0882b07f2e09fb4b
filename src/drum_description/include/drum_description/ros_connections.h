// Whether a node's publishers reach their subscribers yet, for nodes that must not start their streams before (the
// simulator's time, the synth's audio). Header-only, as ros_parameters.h: include it from nodes only (they link
// roscpp).
#pragma once

#include <ros/master.h>
#include <ros/publisher.h>
#include <ros/this_node.h>

#include <map>
#include <set>
#include <string>
#include <vector>

namespace drum_description
{

// The nodes the master lists as subscribers of each topic; empty where the master cannot be asked.
inline std::map<std::string, std::set<std::string>> masterSubscribers()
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

// True once each publisher has a subscriber and is connected to every subscriber the master lists (a recorder that
// is connected does not stand for a synth that is not yet: it would miss the first hits), and every node of `nodes`
// subscribes to one of them (when all start at once, as in a launch file).
inline bool everySubscriberConnected(const std::vector<const ros::Publisher*>& publishers,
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

}  // namespace drum_description
