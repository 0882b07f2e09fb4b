// The in-process ROS master: rosmaster's semantics for names, parameters and registrations (MasterState, no
// network), and the server answering over XML-RPC and calling a node back (MasterServer on the loopback).
#include "drum_recording/ros_master.h"

#include <xmlrpcpp/XmlRpcClient.h>
#include <xmlrpcpp/XmlRpcServer.h>
#include <xmlrpcpp/XmlRpcServerMethod.h>

#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

using drum_recording::MasterServer;
using drum_recording::MasterState;
using drum_recording::NodeCall;
using drum_recording::resolveName;
using XmlRpc::XmlRpcValue;

namespace
{

XmlRpcValue args(std::vector<XmlRpcValue> values)
{
  XmlRpcValue a;
  a.setSize(static_cast<int>(values.size()));
  for (std::size_t i = 0; i < values.size(); ++i)
    a[static_cast<int>(i)] = values[i];
  return a;
}

struct Master
{
  MasterState state{ "http://127.0.0.1:1/" };
  std::vector<NodeCall> owed;

  XmlRpcValue call(const std::string& method, std::vector<XmlRpcValue> values)
  {
    XmlRpcValue params = args(std::move(values));
    return state.call(method, params, owed);
  }
  // The value of a call that must succeed.
  XmlRpcValue value(const std::string& method, std::vector<XmlRpcValue> values)
  {
    XmlRpcValue a = call(method, std::move(values));
    EXPECT_EQ(static_cast<int>(a[0]), 1) << method << ": " << static_cast<std::string>(a[1]);
    return a[2];
  }
};

XmlRpcValue dictionary(const std::string& xml)
{
  int offset = 0;
  return XmlRpcValue(xml, &offset);
}

int freePort()
{
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a));
  socklen_t size = sizeof(a);
  getsockname(fd, reinterpret_cast<sockaddr*>(&a), &size);
  close(fd);
  return ntohs(a.sin_port);
}

}  // namespace

TEST(ResolveName, GlobalPrivateAndRelativeNamesAsRosmaster)
{
  EXPECT_EQ(resolveName("/b//c/", "/a/node"), "/b/c");
  EXPECT_EQ(resolveName("~x", "/a/node"), "/a/node/x");
  EXPECT_EQ(resolveName("x/y", "/a/node"), "/a/x/y");
  EXPECT_EQ(resolveName("x", "/node"), "/x");
}

TEST(MasterState, ADictionaryReplacesTheWholeNamespace)
{
  Master m;
  m.value("setParam", { "/n", "/a",
                        dictionary("<value><struct><member><name>b</name><value><int>1</int></value>"
                                   "</member><member><name>c</name><value><struct><member><name>d"
                                   "</name><value><double>2.5</double></value></member></struct>"
                                   "</value></member></struct></value>") });
  EXPECT_EQ(static_cast<double>(m.value("getParam", { "/n", "/a/c/d" })), 2.5);
  m.value("setParam", { "/n", "/a",
                        dictionary("<value><struct><member><name>e</name><value><int>3</int></value>"
                                   "</member></struct></value>") });
  EXPECT_EQ(static_cast<int>(m.call("getParam", { "/n", "/a/b" })[0]), -1);
  XmlRpcValue a = m.value("getParam", { "/n", "/a" });
  ASSERT_EQ(a.getType(), XmlRpcValue::TypeStruct);
  EXPECT_EQ(a.size(), 1);
  EXPECT_EQ(static_cast<int>(a["e"]), 3);
}

TEST(MasterState, ANameUnderAValueMakesItANamespace)
{
  Master m;
  m.value("setParam", { "/n", "/a", 1 });
  m.value("setParam", { "/n", "/a/b", "two" });
  XmlRpcValue a = m.value("getParam", { "/n", "/a" });
  ASSERT_EQ(a.getType(), XmlRpcValue::TypeStruct);
  EXPECT_EQ(static_cast<std::string>(a["b"]), "two");
  XmlRpcValue names = m.value("getParamNames", { "/n" });
  ASSERT_EQ(names.size(), 1);
  EXPECT_EQ(static_cast<std::string>(names[0]), "/a/b");
}

TEST(MasterState, RelativeAndPrivateKeysResolveAgainstTheCaller)
{
  Master m;
  m.value("setParam", { "/ns/node", "~rate", 10 });
  m.value("setParam", { "/ns/node", "shared", true });
  EXPECT_EQ(static_cast<int>(m.value("getParam", { "/other", "/ns/node/rate" })), 10);
  EXPECT_TRUE(static_cast<bool>(m.value("hasParam", { "/other", "/ns/shared" })));
  EXPECT_FALSE(static_cast<bool>(m.value("hasParam", { "/other", "/shared" })));
}

TEST(MasterState, DeletingAMissingParameterIsAnError)
{
  Master m;
  m.value("setParam", { "/n", "/a/b", 1 });
  m.value("deleteParam", { "/n", "/a/b" });
  EXPECT_EQ(static_cast<int>(m.call("deleteParam", { "/n", "/a/b" })[0]), -1);
  EXPECT_EQ(m.value("getParam", { "/n", "/a" }).size(), 0);
}

TEST(MasterState, SearchParamWalksUpFromTheCallersNamespace)
{
  Master m;
  m.value("setParam", { "/n", "/a/robot_description", "urdf" });
  EXPECT_EQ(static_cast<std::string>(m.value("searchParam", { "/a/b/node", "robot_description" })),
            "/a/robot_description");
  EXPECT_EQ(static_cast<int>(m.call("searchParam", { "/c/node", "robot_description" })[0]), -1);
  m.value("setParam", { "/n", "/robot_description", "top" });
  EXPECT_EQ(static_cast<std::string>(m.value("searchParam", { "/c/node", "robot_description" })), "/robot_description");
}

TEST(MasterState, APublisherGetsTheSubscribersAndTheyAreToldOfIt)
{
  Master m;
  XmlRpcValue publishers = m.value("registerSubscriber", { "/sub", "/t", "std_msgs/Int32", "http://s:1/" });
  EXPECT_EQ(publishers.size(), 0);
  XmlRpcValue subscribers = m.value("registerPublisher", { "/pub", "/t", "std_msgs/Int32", "http://p:2/" });
  ASSERT_EQ(subscribers.size(), 1);
  EXPECT_EQ(static_cast<std::string>(subscribers[0]), "http://s:1/");
  ASSERT_EQ(m.owed.size(), 1u);
  EXPECT_EQ(m.owed[0].api, "http://s:1/");
  EXPECT_EQ(m.owed[0].method, "publisherUpdate");
  EXPECT_EQ(static_cast<std::string>(m.owed[0].params[1]), "/t");
  ASSERT_EQ(m.owed[0].params[2].size(), 1);
  EXPECT_EQ(static_cast<std::string>(m.owed[0].params[2][0]), "http://p:2/");

  m.owed.clear();
  EXPECT_EQ(static_cast<int>(m.value("unregisterPublisher", { "/pub", "/t", "http://p:2/" })), 1);
  ASSERT_EQ(m.owed.size(), 1u);
  EXPECT_EQ(m.owed[0].params[2].size(), 0);
  XmlRpcValue types = m.value("getTopicTypes", { "/n" });
  ASSERT_EQ(types.size(), 1);
  EXPECT_EQ(static_cast<std::string>(types[0][1]), "std_msgs/Int32");
  EXPECT_EQ(m.value("getPublishedTopics", { "/n", "" }).size(), 0);
}

TEST(MasterState, SystemStateListsPublishersSubscribersAndServices)
{
  Master m;
  m.value("registerPublisher", { "/pub", "/t", "std_msgs/Int32", "http://p:2/" });
  m.value("registerSubscriber", { "/sub", "/t", "std_msgs/Int32", "http://s:1/" });
  m.value("registerService", { "/pub", "/srv", "rosrpc://p:3", "http://p:2/" });
  XmlRpcValue state = m.value("getSystemState", { "/n" });
  ASSERT_EQ(state.size(), 3);
  EXPECT_EQ(static_cast<std::string>(state[0][0][1][0]), "/pub");
  EXPECT_EQ(static_cast<std::string>(state[1][0][1][0]), "/sub");
  EXPECT_EQ(static_cast<std::string>(state[2][0][0]), "/srv");
  EXPECT_EQ(static_cast<std::string>(m.value("lookupService", { "/n", "/srv" })), "rosrpc://p:3");
  EXPECT_EQ(static_cast<std::string>(m.value("lookupNode", { "/n", "/sub" })), "http://s:1/");
  EXPECT_EQ(static_cast<int>(m.call("lookupNode", { "/n", "/nobody" })[0]), -1);
}

TEST(MasterState, ANodeRegisteredAgainUnderANewApiReplacesTheOldOne)
{
  Master m;
  m.value("registerPublisher", { "/node", "/t", "std_msgs/Int32", "http://old:1/" });
  m.value("registerService", { "/node", "/srv", "rosrpc://old:2", "http://old:1/" });
  m.owed.clear();
  m.value("registerSubscriber", { "/node", "/u", "std_msgs/Int32", "http://new:1/" });
  ASSERT_EQ(m.owed.size(), 1u);
  EXPECT_EQ(m.owed[0].api, "http://old:1/");
  EXPECT_EQ(m.owed[0].method, "shutdown");
  EXPECT_EQ(static_cast<int>(m.call("lookupService", { "/n", "/srv" })[0]), -1);
  EXPECT_EQ(m.value("getPublishedTopics", { "/n", "" }).size(), 0);
}

TEST(MasterState, ParameterSubscribersGetTheValueTheyNowSee)
{
  Master m;
  m.value("setParam", { "/n", "/a/b", 1 });
  XmlRpcValue now = m.value("subscribeParam", { "/node", "http://s:1/", "/a/b" });
  EXPECT_EQ(static_cast<int>(now), 1);
  m.value("setParam", { "/n", "/a",
                        dictionary("<value><struct><member><name>b</name><value><int>7</int></value>"
                                   "</member></struct></value>") });
  ASSERT_EQ(m.owed.size(), 1u);
  EXPECT_EQ(m.owed[0].method, "paramUpdate");
  EXPECT_EQ(static_cast<std::string>(m.owed[0].params[1]), "/a/b");
  EXPECT_EQ(static_cast<int>(m.owed[0].params[2]), 7);
}

TEST(MasterState, ArgumentsOfTheWrongTypeAreAnError)
{
  Master m;
  XmlRpcValue a = m.call("getParam", { "/n", 3 });
  EXPECT_EQ(static_cast<int>(a[0]), -1);
  EXPECT_NE(static_cast<std::string>(a[1]).find("key"), std::string::npos);
  EXPECT_EQ(static_cast<int>(m.call("registerPublisher", { "/n", "/t" })[0]), -1);
}

// A node's XML-RPC API of the test's own: it takes the master's publisherUpdate.
class PublisherUpdate : public XmlRpc::XmlRpcServerMethod
{
public:
  explicit PublisherUpdate(XmlRpc::XmlRpcServer* server) : XmlRpcServerMethod("publisherUpdate", server) {}
  void execute(XmlRpcValue& params, XmlRpcValue& result) override
  {
    if (params[2].size() == 1)
      publisher = static_cast<std::string>(params[2][0]);
    result = args({ 1, "", 0 });
    received = true;
  }
  std::atomic<bool> received{ false };
  std::string publisher;
};

TEST(MasterServer, AnswersOnTheLoopbackAndCallsTheNodesBack)
{
  const int port = freePort();
  MasterServer master(port);
  EXPECT_EQ(master.uri(), "http://127.0.0.1:" + std::to_string(port) + "/");
  XmlRpc::XmlRpcClient client("127.0.0.1", port, "/");
  XmlRpcValue result;
  ASSERT_TRUE(client.execute("getPid", args({ "/test" }), result));
  EXPECT_EQ(static_cast<int>(result[2]), static_cast<int>(getpid()));
  ASSERT_TRUE(client.execute("setParam", args({ "/test", "/x", 4.5 }), result));
  ASSERT_TRUE(client.execute("getParam", args({ "/test", "/x" }), result));
  EXPECT_EQ(static_cast<double>(result[2]), 4.5);

  XmlRpc::XmlRpcServer node;
  PublisherUpdate update(&node);
  const int node_port = freePort();
  ASSERT_TRUE(node.bindAndListen(node_port));
  const std::string node_api = "http://127.0.0.1:" + std::to_string(node_port) + "/";
  ASSERT_TRUE(client.execute("registerSubscriber", args({ "/sub", "/t", "std_msgs/Int32", node_api }), result));
  ASSERT_TRUE(client.execute("registerPublisher", args({ "/pub", "/t", "std_msgs/Int32", "http://p:2/" }), result));
  for (int i = 0; i < 500 && !update.received; ++i)
    node.work(0.01);
  EXPECT_TRUE(update.received);
  EXPECT_EQ(update.publisher, "http://p:2/");
  client.close();
  node.shutdown();
}
