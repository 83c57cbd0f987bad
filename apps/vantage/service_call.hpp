#pragma once
// Calls a service from the CLI node and waits for the answer.

#include <chrono>
#include <string>

#include "cli.hpp"

namespace vantage::cli {

template <Service S>
typename S::Response call_service(CliNode& cli, const std::string& name,
                                  const typename S::Request& request,
                                  std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
  auto client = cli.node().create_client<S>(name);
  if (!client->wait_for_service(timeout)) {
    throw CommandError("service '" + name +
                       "' is not available (is the node running on ROS_DOMAIN_ID " +
                       std::to_string(cli.context().domain_id()) + "?)");
  }
  auto future = client->async_send_request(request);
  if (future.wait_for(timeout) != std::future_status::ready) {
    throw CommandError("service '" + name + "' did not answer within " +
                       std::to_string(timeout.count()) + " ms");
  }
  auto response = future.get();
  if (!response) throw CommandError("could not send a request to '" + name + "'");
  return *response;
}

/// "/name" for "name" and "/name"; namespaces are kept.
inline std::string absolute_name(const std::string& n) {
  return n.starts_with("/") ? n : "/" + n;
}

}  // namespace vantage::cli
