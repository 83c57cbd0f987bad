// Services (ROS 2 request/reply over rq/ and rr/ topics): in-process and across participants,
// replies correlated with their requests when two clients call concurrently, and clients of a
// missing service reporting it not ready.

#include <atomic>
#include <future>
#include <mutex>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <vantage/executor.hpp>
#include <vantage/node.hpp>

#include "child_process.hpp"
#include "test_support.hpp"
#include <rcl_interfaces/srv/get_parameters.hpp>

namespace vantage {
namespace {

using namespace std::chrono_literals;
using Echo = rcl_interfaces::srv::GetParameters;  // names in, one string value per name out
using testing::unique_topic;
using testing::wait_for;

NodeOptions options_for(const std::shared_ptr<Context>& context) {
  NodeOptions o;
  o.context = context;
  o.start_parameter_services = false;
  return o;
}

/// Answers every name with "<prefix><name>", counting the requests it served.
std::shared_ptr<ServiceServer<Echo>> make_echo_server(Node& node, const std::string& name,
                                                      const std::string& prefix,
                                                      std::atomic<int>* served = nullptr) {
  return node.create_service<Echo>(
      name, [prefix, served](const Echo::Request& req, Echo::Response& resp) {
        for (const auto& n : req.names()) {
          rcl_interfaces::msg::ParameterValue v;
          v.type(static_cast<std::uint8_t>(ParameterType::kString));
          v.string_value(prefix + n);
          resp.values().push_back(v);
        }
        if (served != nullptr) ++*served;
      });
}

Echo::Request request_for(const std::string& name) {
  Echo::Request r;
  r.names().push_back(name);
  return r;
}

/// An executor spinning a node's context in the background.
class Spinner {
 public:
  Spinner(std::shared_ptr<Context> context, std::vector<Node*> nodes)
      : executor_(2, std::move(context)), nodes_(std::move(nodes)) {
    for (Node* n : nodes_) executor_.add_node(*n);
    thread_ = std::thread([this] { executor_.spin(); });
  }
  ~Spinner() {
    executor_.cancel();
    thread_.join();
    for (Node* n : nodes_) executor_.remove_node(*n);
  }

 private:
  MultiThreadedExecutor executor_;
  std::vector<Node*> nodes_;
  std::thread thread_;
};

TEST(ServiceTest, InProcessClientGetsTheReplyOfItsRequest) {
  auto context = testing::make_context(false);
  Node server("server", options_for(context));
  Node client_node("client", options_for(context));
  auto srv = make_echo_server(server, "/echo", "in:");
  auto client = client_node.create_client<Echo>("/echo");
  EXPECT_TRUE(client->service_is_ready());
  SingleThreadedExecutor executor(context);
  executor.add_node(server);
  executor.add_node(client_node);
  std::shared_ptr<const Echo::Response> resp;
  ASSERT_TRUE(client->async_send_request(
      request_for("x"), [&](std::shared_ptr<const Echo::Response> r) { resp = r; }));
  ASSERT_TRUE(executor.spin_until([&] { return resp != nullptr; }, 2s));
  ASSERT_EQ(resp->values().size(), 1u);
  EXPECT_EQ(resp->values()[0].string_value(), "in:x");
  executor.remove_node(server);
  executor.remove_node(client_node);
}

TEST(ServiceTest, RelativeServiceNamesResolveInTheNodeNamespace) {
  auto context = testing::make_context(false);
  NodeOptions o = options_for(context);
  o.node_namespace = "/robot";
  Node server("server", o);
  Node client_node("client", options_for(context));
  auto srv = make_echo_server(server, "~/echo", "");
  EXPECT_EQ(srv->name(), "/robot/server/echo");
  EXPECT_TRUE(client_node.create_client<Echo>("/robot/server/echo")->service_is_ready());
  EXPECT_FALSE(client_node.create_client<Echo>("/server/echo")->service_is_ready());
}

TEST(ServiceTest, SecondServerWithTheSameNameInOneProcessIsRejected) {
  auto context = testing::make_context(false);
  Node a("a", options_for(context));
  Node b("b", options_for(context));
  auto first = make_echo_server(a, "/dup", "");
  EXPECT_THROW(make_echo_server(b, "/dup", ""), std::invalid_argument);
  first.reset();
  EXPECT_NO_THROW(make_echo_server(b, "/dup", ""));
}

TEST(ServiceTest, ClientAcrossParticipantsGetsTheReply) {
  auto server_context = testing::make_context();
  auto client_context = testing::make_context();
  const std::string name = unique_topic("echo");
  Node server("server", options_for(server_context));
  std::atomic<int> served{0};
  auto srv = make_echo_server(server, name, "dds:", &served);
  Node client_node("client", options_for(client_context));
  auto client = client_node.create_client<Echo>(name);
  Spinner s1(server_context, {&server});
  Spinner s2(client_context, {&client_node});
  ASSERT_TRUE(client->wait_for_service(10s));
  auto future = client->async_send_request(request_for("remote"));
  ASSERT_EQ(future.wait_for(5s), std::future_status::ready);
  auto resp = future.get();
  ASSERT_NE(resp, nullptr);
  ASSERT_EQ(resp->values().size(), 1u);
  EXPECT_EQ(resp->values()[0].string_value(), "dds:remote");
  EXPECT_EQ(served.load(), 1);
}

/// Sends `n` requests as fast as possible and checks each reply answers its own request.
void call_concurrently(Client<Echo>& client, const std::string& tag, int n,
                       const std::string& prefix, std::atomic<int>& mismatches,
                       std::atomic<int>& answered) {
  std::vector<std::pair<std::string, std::future<std::shared_ptr<const Echo::Response>>>> calls;
  for (int i = 0; i < n; ++i) {
    const std::string name = tag + "_" + std::to_string(i);
    calls.emplace_back(name, client.async_send_request(request_for(name)));
  }
  for (auto& [name, future] : calls) {
    if (future.wait_for(10s) != std::future_status::ready) continue;
    auto resp = future.get();
    if (resp == nullptr) continue;
    ++answered;
    if (resp->values().size() != 1 || resp->values()[0].string_value() != prefix + name)
      ++mismatches;
  }
}

TEST(ServiceTest, TwoConcurrentClientsOnOneParticipantGetTheirOwnReplies) {
  // Both clients read the same reply topic: each must keep only the replies to its requests.
  auto server_context = testing::make_context();
  auto client_context = testing::make_context();
  const std::string name = unique_topic("echo");
  Node server("server", options_for(server_context));
  auto srv = make_echo_server(server, name, "r:");
  Node n1("client_1", options_for(client_context));
  Node n2("client_2", options_for(client_context));
  auto c1 = n1.create_client<Echo>(name);
  auto c2 = n2.create_client<Echo>(name);
  Spinner s1(server_context, {&server});
  Spinner s2(client_context, {&n1, &n2});
  ASSERT_TRUE(c1->wait_for_service(10s));
  ASSERT_TRUE(c2->wait_for_service(10s));
  std::atomic<int> mismatches{0}, answered{0};
  std::thread t1([&] { call_concurrently(*c1, "one", 50, "r:", mismatches, answered); });
  std::thread t2([&] { call_concurrently(*c2, "two", 50, "r:", mismatches, answered); });
  t1.join();
  t2.join();
  EXPECT_EQ(answered.load(), 100);
  EXPECT_EQ(mismatches.load(), 0);
}

TEST(ServiceTest, TwoConcurrentClientsOnTwoParticipantsGetTheirOwnReplies) {
  auto server_context = testing::make_context();
  auto ca = testing::make_context();
  auto cb = testing::make_context();
  const std::string name = unique_topic("echo");
  Node server("server", options_for(server_context));
  auto srv = make_echo_server(server, name, "p:");
  Node na("client_a", options_for(ca));
  Node nb("client_b", options_for(cb));
  auto c1 = na.create_client<Echo>(name);
  auto c2 = nb.create_client<Echo>(name);
  Spinner s0(server_context, {&server});
  Spinner s1(ca, {&na});
  Spinner s2(cb, {&nb});
  ASSERT_TRUE(c1->wait_for_service(10s));
  ASSERT_TRUE(c2->wait_for_service(10s));
  std::atomic<int> mismatches{0}, answered{0};
  std::thread t1([&] { call_concurrently(*c1, "a", 50, "p:", mismatches, answered); });
  std::thread t2([&] { call_concurrently(*c2, "b", 50, "p:", mismatches, answered); });
  t1.join();
  t2.join();
  EXPECT_EQ(answered.load(), 100);
  EXPECT_EQ(mismatches.load(), 0);
}

TEST(ServiceTest, ConcurrentInProcessClientsGetTheirOwnReplies) {
  auto context = testing::make_context(false);
  Node server("server", options_for(context));
  auto srv = make_echo_server(server, "/local_echo", "l:");
  Node n1("client_1", options_for(context));
  Node n2("client_2", options_for(context));
  auto c1 = n1.create_client<Echo>("/local_echo");
  auto c2 = n2.create_client<Echo>("/local_echo");
  Spinner spinner(context, {&server, &n1, &n2});
  std::atomic<int> mismatches{0}, answered{0};
  std::thread t1([&] { call_concurrently(*c1, "x", 100, "l:", mismatches, answered); });
  std::thread t2([&] { call_concurrently(*c2, "y", 100, "l:", mismatches, answered); });
  t1.join();
  t2.join();
  EXPECT_EQ(answered.load(), 200);
  EXPECT_EQ(mismatches.load(), 0);
}

TEST(ServiceTest, FirstRequestOfANewParticipantIsAnsweredAsSoonAsTheServiceIsReady) {
  // What every CLI call does: a new participant, wait_for_service, one request. The reply must
  // not be lost while the server's side of discovery is still catching up.
  auto server_context = testing::make_context();
  const std::string name = unique_topic("fresh");
  Node server("server", options_for(server_context));
  auto srv = make_echo_server(server, name, "f:");
  Spinner s0(server_context, {&server});
  int lost = 0;
  for (int i = 0; i < 10; ++i) {
    auto client_context = testing::make_context();
    Node client_node("fresh_client", options_for(client_context));
    auto client = client_node.create_client<Echo>(name);
    Spinner s1(client_context, {&client_node});
    ASSERT_TRUE(client->wait_for_service(10s)) << "round " << i;
    auto future = client->async_send_request(request_for(std::to_string(i)));
    if (future.wait_for(3s) != std::future_status::ready) {
      ++lost;
      continue;
    }
    auto resp = future.get();
    ASSERT_NE(resp, nullptr);
    ASSERT_EQ(resp->values().size(), 1u);
    EXPECT_EQ(resp->values()[0].string_value(), "f:" + std::to_string(i));
  }
  EXPECT_EQ(lost, 0) << "requests without a reply out of 10";
}

TEST(ServiceTest, ClientOfAMissingServiceReportsNotReady) {
  auto context = testing::make_context();
  Node node("lonely", options_for(context));
  auto client = node.create_client<Echo>(unique_topic("nobody"));
  EXPECT_FALSE(client->service_is_ready());
  const auto start = std::chrono::steady_clock::now();
  EXPECT_FALSE(client->wait_for_service(300ms));
  const auto waited = std::chrono::steady_clock::now() - start;
  EXPECT_GE(waited, 300ms);
  EXPECT_LT(waited, 2s);
}

TEST(ServiceTest, ClientWithoutDdsCannotSendToAMissingService) {
  auto context = testing::make_context(false);
  Node node("offline", options_for(context));
  auto client = node.create_client<Echo>("/nobody");
  EXPECT_FALSE(client->service_is_ready());
  auto future = client->async_send_request(request_for("x"));
  ASSERT_EQ(future.wait_for(1s), std::future_status::ready);
  EXPECT_EQ(future.get(), nullptr);
}

TEST(ServiceTest, ClientBecomesReadyWhenTheServerAppearsAndNotReadyWhenItGoes) {
  auto server_context = testing::make_context();
  auto client_context = testing::make_context();
  const std::string name = unique_topic("late");
  Node client_node("client", options_for(client_context));
  auto client = client_node.create_client<Echo>(name);
  EXPECT_FALSE(client->service_is_ready());
  {
    Node server("late_server", options_for(server_context));
    auto srv = make_echo_server(server, name, "");
    EXPECT_TRUE(wait_for([&] { return client->service_is_ready(); }, 10s));
  }
  EXPECT_TRUE(wait_for([&] { return !client->service_is_ready(); }, 10s));
}

TEST(ServiceTest, EveryRequestOfShortLivedClientProcessesIsAnswered) {
  // Each `vantage param get` is a new process that calls as soon as the service is ready; no
  // reply may be lost on the way back (the server must not write it before its reply writer
  // has matched the new client's reply reader).
  auto context = testing::make_context();
  NodeOptions o;
  o.context = context;
  const std::string name = testing::unique_name("answering");
  Node node(name, o);
  node.declare_parameter<int>("answer", 42);
  Spinner spinner(context, {&node});
  for (int i = 0; i < 20; ++i) {
    auto r =
        testing::run_vantage({"param", "get", "/" + name, "answer"}, {}, std::chrono::seconds(15));
    ASSERT_EQ(r.exit_code, 0) << "call " << i << " of 20: " << r;  // the first loss is enough
    EXPECT_THAT(r.out, ::testing::HasSubstr("Integer value is: 42"));
  }
}

TEST(ServiceTest, ServiceIsCallableFromTheCli) {
  // The container services answer `vantage component list` in another process: covered in
  // the composition tests; here a node's parameter services answer `vantage param list`.
  auto context = testing::make_context();
  NodeOptions o;
  o.context = context;
  const std::string name = testing::unique_name("param_server");
  Node node(name, o);
  node.declare_parameter<int>("answer", 42);
  Spinner spinner(context, {&node});
  auto r = testing::run_vantage({"param", "get", "/" + name, "answer"});
  EXPECT_EQ(r.exit_code, 0) << r;
  EXPECT_THAT(r.out, ::testing::HasSubstr("Integer value is: 42"));
}

}  // namespace
}  // namespace vantage
