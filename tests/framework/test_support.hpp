#pragma once
// Helpers for framework tests: unique topic names, contexts on the test's DDS domain, waiting.

#include <chrono>
#include <functional>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include <vantage/context.hpp>
#include <vantage/node.hpp>

namespace vantage::testing {

/// "/<suite>_<test>_<suffix>": tests that run in parallel never share a topic.
inline std::string unique_topic(const std::string& suffix) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return "/" + std::string(info->test_suite_name()) + "_" + info->name() + "_" + suffix;
}

/// A context on the loopback interface (domain from ROS_DOMAIN_ID, set by ctest).
inline std::shared_ptr<Context> make_context(bool dds = true) {
  ContextOptions options;
  options.enable_dds = dds;
  options.localhost_only = true;
  return Context::create(options);
}

/// Options for a test node on `context`, without parameter services (fewer DDS endpoints).
inline NodeOptions node_options(const std::shared_ptr<Context>& context) {
  NodeOptions o;
  o.context = context;
  o.start_parameter_services = false;
  return o;
}

/// Polls `done` until it holds or `timeout` passes.
inline bool wait_for(const std::function<bool()>& done,
                     std::chrono::milliseconds timeout = std::chrono::milliseconds(5000)) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

}  // namespace vantage::testing
