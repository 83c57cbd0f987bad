#pragma once
// Services over request/reply topics, as rmw_fastrtps lays them out (rq/<name>Request,
// rr/<name>Reply, correlated by sample identity), so ROS 2 clients and servers interoperate.
// A client and a server in the same process talk directly.

#include <chrono>
#include <future>
#include <memory>
#include <optional>
#include <thread>
#include <string>

#include <vantage/detail/entities.hpp>

namespace vantage {

template <Service S>
class ServiceServer : public detail::ServiceBase {
 public:
  using Request = typename S::Request;
  using Response = typename S::Response;
  using Callback = std::function<void(const Request&, Response&)>;

  ServiceServer(Node& node, std::string name, Callback callback)
      : detail::ServiceBase(node, std::move(name), type_ops<Request>(), type_ops<Response>(),
                            [cb = std::move(callback)](const void* req, void* resp) {
                              cb(*static_cast<const Request*>(req), *static_cast<Response*>(resp));
                            }) {}
};

template <Service S>
class Client : public detail::ClientBase {
 public:
  using Request = typename S::Request;
  using Response = typename S::Response;
  using Callback = std::function<void(std::shared_ptr<const Response>)>;

  Client(Node& node, std::string name)
      : detail::ClientBase(node, std::move(name), type_ops<Request>(), type_ops<Response>()) {}

  /// The callback runs on the executor of the client's node.
  bool async_send_request(const Request& request, Callback callback) {
    return send(std::make_shared<const Request>(request),
                [cb = std::move(callback)](std::shared_ptr<const void> r) {
                  cb(std::static_pointer_cast<const Response>(std::move(r)));
                });
  }

  /// A future fulfilled on the client node's executor (which must be spinning elsewhere).
  std::future<std::shared_ptr<const Response>> async_send_request(const Request& request) {
    auto promise = std::make_shared<std::promise<std::shared_ptr<const Response>>>();
    auto future = promise->get_future();
    if (!async_send_request(request,
                            [promise](std::shared_ptr<const Response> r) { promise->set_value(r); })) {
      promise->set_value(nullptr);
    }
    return future;
  }

  /// Polls until a server is available or the timeout passes.
  bool wait_for_service(Duration timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (!service_is_ready()) {
      if (std::chrono::steady_clock::now() >= end) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return true;
  }
};

}  // namespace vantage
