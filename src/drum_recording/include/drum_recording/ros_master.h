// A ROS master in the process that needs one: the ROS Master API (registration, look-ups and the parameter server,
// with the semantics of rosmaster) over XML-RPC on 127.0.0.1. trial_pipeline --master serves its own with it, so
// that a dataset worker starts no Python master (about 0.11 s of CPU before the first trial, and every call of the
// run in Python).
//
// MasterState is the registry and the parameter tree without a network: each API call in, its answer
// [code, status, value] out, and the calls the master owes nodes (publisherUpdate, paramUpdate, shutdown) queued
// for the caller to make. MasterServer serves it and makes those calls, each on a thread of its own.
#pragma once

#include <xmlrpcpp/XmlRpcServer.h>
#include <xmlrpcpp/XmlRpcValue.h>

#include <atomic>
#include <condition_variable>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace drum_recording
{

// A call the master makes to a node's XML-RPC API (its caller_api).
struct NodeCall
{
  std::string api;
  std::string method;
  XmlRpc::XmlRpcValue params;
};

// Every name the master takes, resolved against the caller's namespace as rosmaster resolves them: `/a/b` as it is,
// `~x` under the caller, `x` in the caller's namespace; repeated and trailing slashes dropped.
std::string resolveName(const std::string& name, const std::string& caller_id);

class MasterState
{
public:
  explicit MasterState(std::string uri);

  // The API's method names, as served.
  static const std::vector<std::string>& methods();

  // One API call: its answer [code, status message, value] (code 1 done, 0 refused, -1 an error such as a missing
  // parameter or arguments of the wrong type). The calls owed to nodes are appended to `owed`.
  XmlRpc::XmlRpcValue call(const std::string& method, XmlRpc::XmlRpcValue& params, std::vector<NodeCall>& owed);

private:
  struct Registration
  {
    std::string caller_id;
    std::string api;
  };
  struct Service
  {
    std::string caller_id;
    std::string service_api;
    std::string caller_api;
  };
  // A parameter namespace (children, possibly none) or one value.
  struct ParamNode
  {
    bool is_value = false;
    XmlRpc::XmlRpcValue value;
    std::map<std::string, ParamNode> children;
  };
  using Registry = std::map<std::string, std::vector<Registration>>;

  XmlRpc::XmlRpcValue dispatch(const std::string& method, XmlRpc::XmlRpcValue& p, std::vector<NodeCall>& owed);
  void registerNode(const std::string& caller_id, const std::string& api, std::vector<NodeCall>& owed);
  void notifyPublishers(const std::string& topic, std::vector<NodeCall>& owed) const;
  void notifyParameter(const std::string& key, std::vector<NodeCall>& owed) const;

  std::optional<XmlRpc::XmlRpcValue> getParam(const std::string& key) const;
  void setParam(const std::string& key, const XmlRpc::XmlRpcValue& value);
  bool deleteParam(const std::string& key);
  const ParamNode* findParam(const std::string& key) const;
  static ParamNode nodeOf(const XmlRpc::XmlRpcValue& value);
  static XmlRpc::XmlRpcValue valueOf(const ParamNode& node);
  static void leafNames(const ParamNode& node, const std::string& prefix, XmlRpc::XmlRpcValue& names);

  std::string uri_;
  std::map<std::string, std::string> nodes_;  // caller_id -> its XML-RPC API
  Registry publishers_, subscribers_, param_subscribers_;
  std::map<std::string, std::string> topic_types_;
  std::map<std::string, Service> services_;
  ParamNode params_;
};

// Serves a MasterState on 127.0.0.1:port from construction to destruction; the calls it owes nodes go out in order
// on a second thread. Throws std::runtime_error when the port cannot be bound.
class MasterServer
{
public:
  explicit MasterServer(int port);
  ~MasterServer();
  MasterServer(const MasterServer&) = delete;
  MasterServer& operator=(const MasterServer&) = delete;

  const std::string& uri() const { return uri_; }

private:
  class Method;
  class LoopbackServer;

  void serve();
  void callNodes();

  std::string uri_;
  MasterState state_;
  std::unique_ptr<LoopbackServer> server_;
  std::vector<std::unique_ptr<Method>> methods_;  // after the server: removed from it before it goes
  std::mutex owed_mutex_;
  std::condition_variable owed_arrived_;
  std::deque<NodeCall> owed_;
  std::atomic<bool> stopping_{ false };
  std::thread serve_thread_;
  std::thread call_thread_;
};

}  // namespace drum_recording
