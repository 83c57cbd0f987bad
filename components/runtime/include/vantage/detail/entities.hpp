#pragma once
// Type-erased cores of publishers, subscriptions, services and clients. The typed wrappers in
// publisher.hpp, subscription.hpp and service.hpp sit on these; the transports (in-process bus,
// Fast DDS) live behind them in the runtime library.

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include <vantage/base/time.hpp>
#include <vantage/qos.hpp>
#include <vantage/serialization/type_ops.hpp>

namespace vantage {

class Node;

/// What a subscription knows about a received message besides its content.
struct MessageInfo {
  Time source_timestamp;    ///< when the publisher wrote it (system time)
  Time received_timestamp;  ///< when it reached this process (system time)
  bool from_intra_process = false;
};

namespace detail {

/// Something an executor can run: a subscription with queued messages, a service with
/// requests, a client with responses.
class Waitable : public std::enable_shared_from_this<Waitable> {
 public:
  virtual ~Waitable() = default;
  virtual bool has_work() const = 0;
  /// Runs at most one callback; false when there was nothing to do.
  virtual bool execute() = 0;
};

class PublisherBase {
 public:
  PublisherBase(Node& node, std::string topic, const TypeOps& type, const QoS& qos);
  ~PublisherBase();
  PublisherBase(const PublisherBase&) = delete;
  PublisherBase& operator=(const PublisherBase&) = delete;

  /// Delivers to the subscriptions of this process (sharing the pointer) and, when another
  /// process subscribes or the topic is transient local, writes it to DDS.
  void publish(std::shared_ptr<const void> message);
  const std::string& topic() const;
  const QoS& qos() const;
  const TypeOps& type() const;
  /// Subscriptions in this process plus those discovered in other processes.
  std::size_t subscription_count() const;
  std::uint64_t published_count() const;
  /// Samples that could not be written to DDS (serialization or write failure).
  std::uint64_t failed_count() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class SubscriptionBase : public Waitable {
 public:
  using Callback = std::function<void(std::shared_ptr<const void>, const MessageInfo&)>;

  SubscriptionBase(Node& node, std::string topic, const TypeOps& type, const QoS& qos,
                   Callback callback);
  ~SubscriptionBase() override;
  SubscriptionBase(const SubscriptionBase&) = delete;
  SubscriptionBase& operator=(const SubscriptionBase&) = delete;

  bool has_work() const override;
  bool execute() override;

  /// Queues a message (transports call this from their threads); KEEP_LAST drops the oldest.
  void enqueue(std::shared_ptr<const void> message, const MessageInfo& info);
  /// Counts a received sample that failed to deserialize (malformed; discarded).
  void count_rejected();

  const std::string& topic() const;
  const QoS& qos() const;
  const TypeOps& type() const;
  Node& node() const;
  std::uint64_t received_count() const;
  std::uint64_t rejected_count() const;
  /// Messages dropped because the queue was full (KEEP_LAST depth).
  std::uint64_t dropped_count() const;
  /// Publishers in this process plus those discovered in other processes.
  std::size_t publisher_count() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A service server: requests in, one reply per request.
class ServiceBase : public Waitable {
 public:
  using Handler = std::function<void(const void* request, void* response)>;

  ServiceBase(Node& node, std::string name, const TypeOps& request_type,
              const TypeOps& response_type, Handler handler);
  ~ServiceBase() override;
  ServiceBase(const ServiceBase&) = delete;
  ServiceBase& operator=(const ServiceBase&) = delete;

  bool has_work() const override;
  bool execute() override;
  const std::string& name() const;

  /// An in-process client's request; `reply` runs with the response.
  void enqueue_local(std::shared_ptr<const void> request,
                     std::function<void(std::shared_ptr<const void>)> reply);

 private:
  friend struct ServiceDds;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class ClientBase : public Waitable {
 public:
  using ResponseCallback = std::function<void(std::shared_ptr<const void>)>;

  ClientBase(Node& node, std::string name, const TypeOps& request_type,
             const TypeOps& response_type);
  ~ClientBase() override;
  ClientBase(const ClientBase&) = delete;
  ClientBase& operator=(const ClientBase&) = delete;

  bool has_work() const override;
  bool execute() override;

  /// Sends a request; the callback runs on the node's executor with the response. Returns
  /// false when the request could not be sent.
  bool send(std::shared_ptr<const void> request, ResponseCallback callback);
  /// A server exists (in this process, or matched over DDS).
  bool service_is_ready() const;
  /// Drops the callbacks of requests still waiting for a response.
  void cancel_pending();
  const std::string& name() const;

  /// Transports deliver responses here.
  void deliver(std::uint64_t request_id, std::shared_ptr<const void> response);

 private:
  friend struct ClientDds;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace detail
}  // namespace vantage
