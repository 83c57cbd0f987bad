#include <vantage/qos.hpp>

#include <fmt/format.h>

namespace vantage {

bool qos_compatible(const QoS& offered, const QoS& requested, std::string* reason) {
  if (offered.reliability == Reliability::kBestEffort &&
      requested.reliability == Reliability::kReliable) {
    if (reason) *reason = "the publisher is best effort and the subscription requires reliable";
    return false;
  }
  if (offered.durability == Durability::kVolatile &&
      requested.durability == Durability::kTransientLocal) {
    if (reason) *reason = "the publisher is volatile and the subscription requires transient local";
    return false;
  }
  return true;
}

std::string to_string(const QoS& qos) {
  return fmt::format("{}, {}, {}", qos.reliability == Reliability::kReliable ? "reliable" : "best effort",
                     qos.durability == Durability::kVolatile ? "volatile" : "transient local",
                     qos.history == History::kKeepAll ? std::string("keep all")
                                                      : fmt::format("keep last {}", qos.depth));
}

}  // namespace vantage
