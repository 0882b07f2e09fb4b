// The nodelet of a node class: it holds one node object, made from the nodelet's handles at onInit (a node that throws
// is a nodelet that does not load, its error logged), and lends it to a program that holds the nodelet
// (trial_pipeline). Header-only, as ros_parameters.h: include it from nodelets only (they link nodelet).
#pragma once

#include <nodelet/nodelet.h>

#include <exception>
#include <memory>

namespace drum_description
{

template <class Node>
class NodeNodelet : public nodelet::Nodelet
{
public:
  // The node, once loaded.
  Node& node() { return *node_; }

protected:
  // The handles the node is made from: the manager's single-threaded queue, unless a nodelet says otherwise.
  virtual ros::NodeHandle nodeHandle() { return getNodeHandle(); }
  virtual ros::NodeHandle privateHandle() { return getPrivateNodeHandle(); }
  // For a nodelet whose members the node's callbacks use: the node goes first.
  void releaseNode() { node_.reset(); }

private:
  void onInit() override
  {
    try
    {
      node_ = std::make_unique<Node>(nodeHandle(), privateHandle());
    }
    catch (const std::exception& e)
    {
      NODELET_FATAL("%s", e.what());
      throw;
    }
  }

  std::unique_ptr<Node> node_;
};

}  // namespace drum_description
