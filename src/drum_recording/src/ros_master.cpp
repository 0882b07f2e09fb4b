#include "drum_recording/ros_master.h"

#include <xmlrpcpp/XmlRpcClient.h>
#include <xmlrpcpp/XmlRpcException.h>
#include <xmlrpcpp/XmlRpcServerMethod.h>
#include <xmlrpcpp/XmlRpcSocket.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace drum_recording
{
namespace
{

using XmlRpc::XmlRpcValue;

const char* const MASTER_ID = "/master";

XmlRpcValue answer(int code, const std::string& status, const XmlRpcValue& value)
{
  XmlRpcValue a;
  a[0] = code;
  a[1] = status;
  a[2] = value;
  return a;
}

XmlRpcValue emptyList()
{
  XmlRpcValue v;
  v.setSize(0);
  return v;
}

XmlRpcValue emptyStruct()
{
  XmlRpcValue v;
  v.begin();  // makes it a struct
  return v;
}

XmlRpcValue listOf(const std::vector<std::string>& items)
{
  XmlRpcValue v = emptyList();
  for (std::size_t i = 0; i < items.size(); ++i)
    v[static_cast<int>(i)] = items[i];
  return v;
}

std::string text(XmlRpcValue& v, const char* what)
{
  if (v.getType() != XmlRpcValue::TypeString)
    throw std::invalid_argument(std::string(what) + " must be a string");
  return static_cast<std::string&>(v);
}

std::vector<std::string> partsOf(const std::string& key)
{
  std::vector<std::string> parts;
  std::size_t i = 0;
  while (i < key.size())
  {
    const std::size_t j = std::min(key.find('/', i), key.size());
    if (j > i)
      parts.push_back(key.substr(i, j - i));
    i = j + 1;
  }
  return parts;
}

std::string joined(const std::vector<std::string>& parts, std::size_t count)
{
  std::string name;
  for (std::size_t i = 0; i < count; ++i)
    name += "/" + parts[i];
  return name.empty() ? "/" : name;
}

// `a` is `b` or a name under it.
bool within(const std::string& a, const std::string& b)
{
  return a == b || b == "/" || (a.size() > b.size() && a.compare(0, b.size(), b) == 0 && a[b.size()] == '/');
}

}  // namespace

std::string resolveName(const std::string& name, const std::string& caller_id)
{
  std::string full;
  if (!name.empty() && name[0] == '/')
    full = name;
  else if (!name.empty() && name[0] == '~')
    full = caller_id + "/" + name.substr(1);
  else
  {
    const std::vector<std::string> caller = partsOf(caller_id);
    full = joined(caller, caller.empty() ? 0 : caller.size() - 1) + "/" + name;
  }
  const std::vector<std::string> parts = partsOf(full);
  return joined(parts, parts.size());
}

MasterState::MasterState(std::string uri) : uri_(std::move(uri)) {}

const std::vector<std::string>& MasterState::methods()
{
  static const std::vector<std::string> names = {
    "registerService",
    "unregisterService",
    "registerSubscriber",
    "unregisterSubscriber",
    "registerPublisher",
    "unregisterPublisher",
    "lookupNode",
    "lookupService",
    "getPublishedTopics",
    "getTopicTypes",
    "getSystemState",
    "getUri",
    "getPid",
    "shutdown",
    "deleteParam",
    "setParam",
    "getParam",
    "searchParam",
    "subscribeParam",
    "unsubscribeParam",
    "hasParam",
    "getParamNames",
  };
  return names;
}

XmlRpcValue MasterState::call(const std::string& method, XmlRpcValue& params, std::vector<NodeCall>& owed)
{
  try
  {
    if (params.getType() != XmlRpcValue::TypeArray || params.size() < 1)
      throw std::invalid_argument("the first argument must be the caller's id");
    return dispatch(method, params, owed);
  }
  catch (const std::invalid_argument& e)
  {
    return answer(-1, method + ": " + e.what(), 0);
  }
  catch (const XmlRpc::XmlRpcException& e)
  {
    return answer(-1, method + ": arguments of the wrong type (" + e.getMessage() + ")", 0);
  }
}

XmlRpcValue MasterState::dispatch(const std::string& method, XmlRpcValue& p, std::vector<NodeCall>& owed)
{
  const auto arg = [&p, &method](int i, const char* what) -> std::string {
    if (p.size() <= i)
      throw std::invalid_argument(std::string("missing argument ") + what);
    return text(p[i], what);
  };
  const std::string caller_id = arg(0, "caller_id");
  const auto name = [&](int i, const char* what) { return resolveName(arg(i, what), caller_id); };

  if (method == "getUri")
    return answer(1, "", uri_);
  if (method == "getPid")
    return answer(1, "", static_cast<int>(getpid()));
  if (method == "shutdown")
    return answer(0, "this master lives as long as the process that serves it", 0);
  if (method == "lookupNode")
  {
    const auto node = nodes_.find(name(1, "node"));
    if (node == nodes_.end())
      return answer(-1, "unknown node " + name(1, "node"), "");
    return answer(1, "", node->second);
  }

  // Registrations.
  const bool is_publisher = method == "registerPublisher" || method == "unregisterPublisher";
  const bool is_subscriber = method == "registerSubscriber" || method == "unregisterSubscriber";
  if (is_publisher || is_subscriber)
  {
    const std::string topic = name(1, "topic");
    Registry& registry = is_publisher ? publishers_ : subscribers_;
    const bool registering = method[0] == 'r';
    const std::string api = arg(registering ? 3 : 2, "caller_api");
    std::vector<Registration>& registered = registry[topic];
    const auto same = [&](const Registration& r) { return r.caller_id == caller_id && r.api == api; };
    if (!registering)
    {
      const auto gone = std::remove_if(registered.begin(), registered.end(), same);
      const int count = static_cast<int>(registered.end() - gone);
      registered.erase(gone, registered.end());
      if (is_publisher && count)
        notifyPublishers(topic, owed);
      return answer(1, "unregistered", count);
    }
    const std::string type = arg(2, "topic_type");
    registerNode(caller_id, api, owed);
    std::vector<Registration>& now = registry[topic];  // registerNode may have dropped an older registration
    if (std::none_of(now.begin(), now.end(), same))
      now.push_back({ caller_id, api });
    std::string& known = topic_types_[topic];
    if (known.empty() || known == "*")
      known = type;
    std::vector<std::string> peers;
    for (const Registration& r : (is_publisher ? subscribers_ : publishers_)[topic])
      peers.push_back(r.api);
    if (is_publisher)
      notifyPublishers(topic, owed);
    return answer(1, "registered " + topic, listOf(peers));
  }
  if (method == "registerService")
  {
    const std::string service = name(1, "service"), caller_api = arg(3, "caller_api");
    registerNode(caller_id, caller_api, owed);
    services_[service] = { caller_id, arg(2, "service_api"), caller_api };
    return answer(1, "registered " + service, 0);
  }
  if (method == "unregisterService")
  {
    const auto service = services_.find(name(1, "service"));
    if (service == services_.end() || service->second.service_api != arg(2, "service_api"))
      return answer(1, "not registered", 0);
    services_.erase(service);
    return answer(1, "unregistered", 1);
  }
  if (method == "lookupService")
  {
    const auto service = services_.find(name(1, "service"));
    if (service == services_.end())
      return answer(-1, "no provider of " + name(1, "service"), "");
    return answer(1, "", service->second.service_api);
  }
  if (method == "getPublishedTopics" || method == "getTopicTypes")
  {
    const bool published_only = method == "getPublishedTopics";
    const std::string subgraph = published_only && !arg(1, "subgraph").empty() ? name(1, "subgraph") : "/";
    XmlRpcValue topics = emptyList();
    for (const auto& [topic, type] : topic_types_)
    {
      const auto pubs = publishers_.find(topic);
      if (published_only && (pubs == publishers_.end() || pubs->second.empty() || !within(topic, subgraph)))
        continue;
      topics[topics.size()] = listOf({ topic, type });
    }
    return answer(1, "", topics);
  }
  if (method == "getSystemState")
  {
    XmlRpcValue state = emptyList();
    for (const Registry* registry : { &publishers_, &subscribers_ })
    {
      XmlRpcValue entries = emptyList();
      for (const auto& [topic, registered] : *registry)
      {
        if (registered.empty())
          continue;
        std::vector<std::string> ids;
        for (const Registration& r : registered)
          ids.push_back(r.caller_id);
        XmlRpcValue entry;
        entry[0] = topic;
        entry[1] = listOf(ids);
        entries[entries.size()] = entry;
      }
      state[state.size()] = entries;
    }
    XmlRpcValue services = emptyList();
    for (const auto& [service, provider] : services_)
    {
      XmlRpcValue entry;
      entry[0] = service;
      entry[1] = listOf({ provider.caller_id });
      services[services.size()] = entry;
    }
    state[2] = services;
    return answer(1, "", state);
  }

  // The parameter server.
  if (method == "getParamNames")
  {
    XmlRpcValue names = emptyList();
    leafNames(params_, "", names);
    return answer(1, "", names);
  }
  const std::string key = name(1, "key");
  if (method == "setParam")
  {
    if (p.size() < 3)
      throw std::invalid_argument("missing argument value");
    if (key == "/" && p[2].getType() != XmlRpcValue::TypeStruct)
      throw std::invalid_argument("only a dictionary can be set at /");
    setParam(key, p[2]);
    notifyParameter(key, owed);
    return answer(1, "parameter " + key + " set", 0);
  }
  if (method == "getParam")
  {
    const std::optional<XmlRpcValue> value = getParam(key);
    if (!value)
      return answer(-1, "Parameter [" + key + "] is not set", 0);
    return answer(1, "", *value);
  }
  if (method == "hasParam")
    return answer(1, key, findParam(key) != nullptr);
  if (method == "deleteParam")
  {
    if (!deleteParam(key))
      return answer(-1, "parameter " + key + " is not set", 0);
    notifyParameter(key, owed);
    return answer(1, "parameter " + key + " deleted", 0);
  }
  if (method == "searchParam")
  {
    // The first name of the key, looked for in the caller's namespace and then in each one above it.
    const std::string asked = arg(1, "key");
    if (!asked.empty() && asked[0] == '/')
      return findParam(key) ? answer(1, "", key) : answer(-1, "cannot find " + asked, 0);
    const std::vector<std::string> key_parts = partsOf(asked), caller = partsOf(caller_id);
    if (key_parts.empty())
      throw std::invalid_argument("an empty key");
    for (std::size_t depth = caller.empty() ? 0 : caller.size() - 1;; --depth)
    {
      const std::string ns = depth ? joined(caller, depth) : "";
      if (findParam(ns + "/" + key_parts[0]))
        return answer(1, "", resolveName(ns + "/" + asked, caller_id));
      if (depth == 0)
        return answer(-1, "cannot find " + asked, 0);
    }
  }
  if (method == "subscribeParam" || method == "unsubscribeParam")
  {
    const std::string api = arg(1, "caller_api");
    const std::string subscribed = name(2, "key");
    std::vector<Registration>& subscribers = param_subscribers_[subscribed];
    const auto same = [&](const Registration& r) { return r.caller_id == caller_id && r.api == api; };
    if (method == "unsubscribeParam")
    {
      const auto gone = std::remove_if(subscribers.begin(), subscribers.end(), same);
      const int count = static_cast<int>(subscribers.end() - gone);
      subscribers.erase(gone, subscribers.end());
      return answer(1, "unsubscribed", count);
    }
    registerNode(caller_id, api, owed);
    std::vector<Registration>& now = param_subscribers_[subscribed];
    if (std::none_of(now.begin(), now.end(), same))
      now.push_back({ caller_id, api });
    const std::optional<XmlRpcValue> value = getParam(subscribed);
    return answer(1, "subscribed to " + subscribed, value ? *value : emptyStruct());
  }
  return answer(-1, "unknown method " + method, 0);
}

// A node that registers again under a new API is a new process of that name: the old one is told to shut down and
// everything it registered goes, as rosmaster does.
void MasterState::registerNode(const std::string& caller_id, const std::string& api, std::vector<NodeCall>& owed)
{
  std::string& known = nodes_[caller_id];
  if (!known.empty() && known != api)
  {
    XmlRpcValue params;
    params[0] = MASTER_ID;
    params[1] = "a new node registered as " + caller_id;
    owed.push_back({ known, "shutdown", params });
    const auto theirs = [&caller_id](const Registration& r) { return r.caller_id == caller_id; };
    for (Registry* registry : { &publishers_, &subscribers_, &param_subscribers_ })
      for (auto& [topic, registered] : *registry)
      {
        const auto gone = std::remove_if(registered.begin(), registered.end(), theirs);
        const bool dropped = gone != registered.end();
        registered.erase(gone, registered.end());
        if (dropped && registry == &publishers_)
          notifyPublishers(topic, owed);
      }
    for (auto s = services_.begin(); s != services_.end();)
      s = s->second.caller_id == caller_id ? services_.erase(s) : std::next(s);
  }
  known = api;
}

void MasterState::notifyPublishers(const std::string& topic, std::vector<NodeCall>& owed) const
{
  const auto subs = subscribers_.find(topic);
  if (subs == subscribers_.end() || subs->second.empty())
    return;
  std::vector<std::string> apis;
  const auto pubs = publishers_.find(topic);
  if (pubs != publishers_.end())
    for (const Registration& r : pubs->second)
      apis.push_back(r.api);
  XmlRpcValue params;
  params[0] = MASTER_ID;
  params[1] = topic;
  params[2] = listOf(apis);
  for (const Registration& r : subs->second)
    owed.push_back({ r.api, "publisherUpdate", params });
}

// After `key` was set or deleted: each subscriber to it, to a name under it or to a namespace above it gets the
// value it now sees (an empty dictionary where there is none), as rosmaster sends them.
void MasterState::notifyParameter(const std::string& key, std::vector<NodeCall>& owed) const
{
  for (const auto& [subscribed, subscribers] : param_subscribers_)
  {
    std::string updated;
    if (within(subscribed, key))
      updated = subscribed;
    else if (within(key, subscribed))
      updated = key;
    else
      continue;
    const std::optional<XmlRpcValue> value = getParam(updated);
    XmlRpcValue params;
    params[0] = MASTER_ID;
    params[1] = updated;
    params[2] = value ? *value : emptyStruct();
    for (const Registration& r : subscribers)
      owed.push_back({ r.api, "paramUpdate", params });
  }
}

const MasterState::ParamNode* MasterState::findParam(const std::string& key) const
{
  const ParamNode* node = &params_;
  for (const std::string& part : partsOf(key))
  {
    if (node->is_value)
      return nullptr;
    const auto child = node->children.find(part);
    if (child == node->children.end())
      return nullptr;
    node = &child->second;
  }
  return node;
}

std::optional<XmlRpcValue> MasterState::getParam(const std::string& key) const
{
  const ParamNode* node = findParam(key);
  if (!node)
    return std::nullopt;
  return valueOf(*node);
}

// A dictionary replaces the whole namespace at `key` (rosmaster's setParam); a name under a value makes that value a
// namespace.
void MasterState::setParam(const std::string& key, const XmlRpcValue& value)
{
  const std::vector<std::string> parts = partsOf(key);
  if (parts.empty())
  {
    params_ = nodeOf(value);
    return;
  }
  ParamNode* node = &params_;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i)
  {
    ParamNode& child = node->children[parts[i]];
    if (child.is_value)
      child = ParamNode{};
    node = &child;
  }
  node->children[parts.back()] = nodeOf(value);
}

bool MasterState::deleteParam(const std::string& key)
{
  const std::vector<std::string> parts = partsOf(key);
  if (parts.empty())
    return false;
  ParamNode* node = &params_;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i)
  {
    const auto child = node->children.find(parts[i]);
    if (node->is_value || child == node->children.end())
      return false;
    node = &child->second;
  }
  return !node->is_value && node->children.erase(parts.back()) == 1;
}

MasterState::ParamNode MasterState::nodeOf(const XmlRpcValue& value)
{
  ParamNode node;
  if (value.getType() != XmlRpcValue::TypeStruct)
  {
    node.is_value = true;
    node.value = value;
    return node;
  }
  for (const auto& [name, child] : value)
    node.children[name] = nodeOf(child);
  return node;
}

XmlRpcValue MasterState::valueOf(const ParamNode& node)
{
  if (node.is_value)
    return node.value;
  XmlRpcValue value = emptyStruct();
  for (const auto& [name, child] : node.children)
    value[name] = valueOf(child);
  return value;
}

void MasterState::leafNames(const ParamNode& node, const std::string& prefix, XmlRpcValue& names)
{
  if (node.is_value)
  {
    names[names.size()] = prefix;
    return;
  }
  for (const auto& [name, child] : node.children)
    leafNames(child, prefix + "/" + name, names);
}

// ---------------------------------------------------------------------------------------------- the server

// XmlRpcServer binds every interface; this one listens on the loopback alone, as the private masters before it did.
class MasterServer::LoopbackServer : public XmlRpc::XmlRpcServer
{
public:
  void listenOnLoopback(int port)
  {
    const int fd = socket(AF_INET, SOCK_STREAM, 0);
    if (fd < 0)
      throw std::runtime_error(std::string("ROS master: no socket: ") + std::strerror(errno));
    const int yes = 1;
    setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_port = htons(static_cast<uint16_t>(port));
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)) != 0 || listen(fd, 64) != 0)
    {
      const std::string why = std::strerror(errno);
      ::close(fd);
      throw std::runtime_error("ROS master: cannot listen on 127.0.0.1:" + std::to_string(port) + ": " + why);
    }
    XmlRpc::XmlRpcSocket::setNonBlocking(fd);
    setfd(fd);
    _disp.addSource(this, XmlRpc::XmlRpcDispatch::ReadableEvent);
  }
};

class MasterServer::Method : public XmlRpc::XmlRpcServerMethod
{
public:
  Method(const std::string& name, MasterServer& owner) : XmlRpcServerMethod(name, owner.server_.get()), owner_(owner) {}

  void execute(XmlRpc::XmlRpcValue& params, XmlRpc::XmlRpcValue& result) override
  {
    std::vector<NodeCall> owed;
    result = owner_.state_.call(_name, params, owed);
    if (owed.empty())
      return;
    std::lock_guard<std::mutex> lock(owner_.owed_mutex_);
    owner_.owed_.insert(owner_.owed_.end(), owed.begin(), owed.end());
    owner_.owed_arrived_.notify_one();
  }

private:
  MasterServer& owner_;
};

MasterServer::MasterServer(int port)
  : uri_("http://127.0.0.1:" + std::to_string(port) + "/")
  , state_(uri_)
  , server_(std::make_unique<LoopbackServer>())
{
  server_->listenOnLoopback(port);
  for (const std::string& name : MasterState::methods())
    methods_.push_back(std::make_unique<Method>(name, *this));
  serve_thread_ = std::thread([this] { serve(); });
  call_thread_ = std::thread([this] { callNodes(); });
}

MasterServer::~MasterServer()
{
  stopping_ = true;
  owed_arrived_.notify_one();
  serve_thread_.join();
  call_thread_.join();
  methods_.clear();
  server_->shutdown();
}

void MasterServer::serve()
{
  while (!stopping_)
    server_->work(0.1);
}

void MasterServer::callNodes()
{
  for (;;)
  {
    NodeCall call;
    {
      std::unique_lock<std::mutex> lock(owed_mutex_);
      owed_arrived_.wait(lock, [this] { return stopping_ || !owed_.empty(); });
      if (owed_.empty())
        return;
      call = std::move(owed_.front());
      owed_.pop_front();
    }
    // http://HOST:PORT/PATH; a node that has gone refuses at once, and the call is dropped as rosmaster drops it.
    const std::string::size_type host_at = call.api.find("://");
    if (host_at == std::string::npos)
      continue;
    const std::string rest = call.api.substr(host_at + 3);
    const std::string::size_type colon = rest.find(':'), slash = rest.find('/', colon == std::string::npos ? 0 : colon);
    if (colon == std::string::npos)
      continue;
    const std::string host = rest.substr(0, colon);
    const int node_port = std::atoi(rest.substr(colon + 1, slash - colon - 1).c_str());
    const std::string path = slash == std::string::npos ? "/" : rest.substr(slash);
    XmlRpc::XmlRpcClient client(host.c_str(), node_port, path.c_str());
    XmlRpc::XmlRpcValue result;
    client.execute(call.method.c_str(), call.params, result);
    client.close();
  }
}

}  // namespace drum_recording
