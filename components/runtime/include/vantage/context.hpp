#pragma once
// The process-wide state of the framework: one DDS participant (created on first use), the
// in-process bus through which publishers and subscriptions of the same context exchange
// messages without copies, the clocks, and shutdown.

#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <vantage/clock.hpp>

namespace vantage {

namespace detail {
class InProcessBus;
class DdsParticipant;
class ClockFeed;
}  // namespace detail

struct ContextOptions {
  /// DDS domain; -1 reads ROS_DOMAIN_ID (0 when unset).
  int domain_id = -1;
  /// False: everything stays in the process (deterministic simulation, sanitizer runs).
  bool enable_dds = true;
  /// Restrict DDS to the loopback interface; unset reads ROS_LOCALHOST_ONLY=1.
  std::optional<bool> localhost_only;
  /// Offer the shared-memory transport to peers on the same host (UDP is always offered).
  /// False for processes that stand for different machines (a robot and its base station),
  /// whose traffic must cross the network even when they share a host.
  bool shared_memory = true;
  /// Seconds a silent peer participant stays matched (DDS participant lease; announcements
  /// go out ten times per lease, at most every 0.5 s). Short: a crashed peer is noticed soon.
  /// Longer than a link's cuts: the peers stay matched through a cut, and reliable writers
  /// send again only what was lost rather than their whole transient-local history.
  double participant_lease_s = 5.0;
  /// Participant name seen by DDS tools.
  std::string participant_name = "vantage";
};

class Context : public std::enable_shared_from_this<Context> {
 public:
  static std::shared_ptr<Context> create(ContextOptions options = {});
  /// The context of the process (created on first use with default options).
  static std::shared_ptr<Context> default_context();

  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  int domain_id() const { return domain_id_; }
  bool dds_enabled() const { return options_.enable_dds; }
  bool localhost_only() const { return localhost_only_; }
  const ContextOptions& options() const { return options_; }

  bool ok() const;
  /// Stops every executor spinning nodes of this context and runs the shutdown callbacks.
  void shutdown();
  void on_shutdown(std::function<void()> callback);

  Clock& system_clock() { return system_clock_; }
  Clock& steady_clock() { return steady_clock_; }
  /// Simulated time, fed by /clock (or directly by a simulation executor).
  Clock& sim_clock();

  // Runtime internals.
  detail::InProcessBus& bus() { return *bus_; }
  /// The DDS participant, created on first call; nullptr when DDS is disabled or failed (the
  /// failure is logged once).
  detail::DdsParticipant* dds();
  /// Executors register to be woken at shutdown.
  void add_shutdown_signal(WakeSignal* signal);
  void remove_shutdown_signal(WakeSignal* signal);

 private:
  explicit Context(ContextOptions options);

  ContextOptions options_;
  int domain_id_ = 0;
  bool localhost_only_ = false;
  Clock system_clock_{ClockType::kSystem};
  Clock steady_clock_{ClockType::kSteady};
  Clock sim_clock_{ClockType::kSimulated};
  std::unique_ptr<detail::InProcessBus> bus_;
  std::once_flag dds_once_;
  std::unique_ptr<detail::DdsParticipant> dds_;
  std::once_flag clock_feed_once_;
  std::unique_ptr<detail::ClockFeed> clock_feed_;
  mutable std::mutex mutex_;
  bool ok_ = true;
  std::vector<std::function<void()>> shutdown_callbacks_;
  std::vector<WakeSignal*> shutdown_signals_;
};

}  // namespace vantage
