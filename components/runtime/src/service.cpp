#include <atomic>
#include <condition_variable>
#include <deque>
#include <map>
#include <set>

#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/rtps/common/InstanceHandle.h>

#include <vantage/node.hpp>

#include "dds_participant.hpp"
#include "inprocess_bus.hpp"

namespace vantage::detail {

namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;

namespace {

std::shared_ptr<void> make_message(const TypeOps& type) {
  return std::shared_ptr<void>(type.create(), type.destroy);
}

std::uint64_t sequence_number(const rtps::SequenceNumber_t& s) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(s.high)) << 32) | s.low;
}

// A reader and a writer on one DDS topic pair, for services and clients.
struct DdsPair {
  DdsParticipant* dds = nullptr;
  dds::DataReader* reader = nullptr;
  dds::DataWriter* writer = nullptr;
  EndpointInfo reader_endpoint;
  EndpointInfo writer_endpoint;

  bool create(Node& node, const std::string& read_topic, const TypeOps& read_type,
              const std::string& write_topic, const TypeOps& write_type,
              dds::DataReaderListener* listener,
              dds::DataWriterListener* writer_listener = nullptr) {
    dds = node.context().dds();
    if (dds == nullptr) return false;
    std::string error;
    dds::Topic* rt = dds->topic(read_topic, std::string(read_type.dds_type), &read_type, &error);
    dds::Topic* wt =
        rt ? dds->topic(write_topic, std::string(write_type.dds_type), &write_type, &error)
           : nullptr;
    if (rt == nullptr || wt == nullptr) {
      node.logger().error("service endpoints stay in this process: {}", error);
      return false;
    }
    const QoS qos = QoS::services();
    writer = dds->publisher()->create_datawriter(
        wt, dds->writer_qos(qos, false), writer_listener,
        writer_listener ? dds::StatusMask::publication_matched() : dds::StatusMask::none());
    reader = dds->subscriber()->create_datareader(rt, dds->reader_qos(qos, false), listener,
                                                  dds::StatusMask::data_available());
    if (reader == nullptr || writer == nullptr) {
      node.logger().error("could not create DDS endpoints for {} / {}", read_topic, write_topic);
      return false;
    }
    reader_endpoint = {read_topic, std::string(read_type.dds_type), false, true,
                       qos,        guid_bytes(reader->guid())};
    writer_endpoint = {write_topic, std::string(write_type.dds_type), true, true,
                       qos,         guid_bytes(writer->guid())};
    dds->add_local_endpoint(reader_endpoint);
    dds->add_local_endpoint(writer_endpoint);
    return true;
  }

  void destroy() {
    if (dds == nullptr) return;
    if (reader != nullptr) {
      reader->set_listener(nullptr);
      dds->remove_local_endpoint(reader_endpoint);
      dds->subscriber()->delete_datareader(reader);
    }
    if (writer != nullptr) {
      writer->set_listener(nullptr);
      dds->remove_local_endpoint(writer_endpoint);
      dds->publisher()->delete_datawriter(writer);
    }
    reader = nullptr;
    writer = nullptr;
  }

  bool matched() const {
    if (reader == nullptr || writer == nullptr) return false;
    dds::PublicationMatchedStatus pub;
    dds::SubscriptionMatchedStatus sub;
    writer->get_publication_matched_status(pub);
    reader->get_subscription_matched_status(sub);
    return pub.current_count > 0 && sub.current_count > 0;
  }
};

}  // namespace

// The readers a reply writer is matched with. A client's request can arrive before its reply
// reader is matched with the service's writer (discovery of the two endpoints is independent,
// and slow on a loaded machine); a reply written then would be lost, so the service holds it
// until the match (or a deadline) and `on_match` tells it to look again.
class MatchedReaders : public dds::DataWriterListener {
 public:
  void on_publication_matched(dds::DataWriter*,
                              const dds::PublicationMatchedStatus& info) override {
    rtps::GUID_t guid;
    rtps::iHandle2GUID(guid, info.last_subscription_handle);
    {
      std::lock_guard lock(mutex_);
      if (info.current_count_change > 0) {
        readers_.insert(guid);
      } else if (info.current_count_change < 0) {
        readers_.erase(guid);
      }
    }
    if (info.current_count_change > 0 && on_match) on_match();
  }

  bool contains(const rtps::GUID_t& reader) const {
    std::lock_guard lock(mutex_);
    return readers_.contains(reader);
  }

  /// Called on Fast DDS's thread when a reader is matched; set before the writer exists.
  std::function<void()> on_match;

 private:
  mutable std::mutex mutex_;
  std::set<rtps::GUID_t> readers_;
};

// ---------------------------------------------------------------------------------------------
struct ServiceBase::Impl : public dds::DataReaderListener {
  struct Request {
    std::shared_ptr<const void> message;
    std::function<void(std::shared_ptr<const void>)> local_reply;
    rtps::SampleIdentity identity;
    /// The client named its reply reader (identity.writer_guid() is that reader).
    bool names_reply_reader = false;
  };

  /// A reply waits this long for its client's reply reader to be matched; then it is sent
  /// anyway (and most likely lost: the client gave up or its discovery failed).
  static constexpr std::chrono::seconds kReplyMatchTimeout{5};

  struct HeldReply {
    std::shared_ptr<void> response;
    rtps::SampleIdentity identity;
    std::chrono::steady_clock::time_point deadline;
  };

  ServiceBase& self;
  Node& node;
  std::string name;
  const TypeOps& request_type;
  const TypeOps& response_type;
  Handler handler;
  DdsPair pair;
  MatchedReaders reply_readers;
  std::mutex mutex;
  std::deque<Request> queue;
  std::atomic<std::size_t> queued{0};
  std::vector<HeldReply> held;  // guarded by `mutex`
  std::atomic<bool> match_seen{false};
  bool registered = false;

  Impl(ServiceBase& s, Node& n, std::string nm, const TypeOps& req, const TypeOps& resp, Handler h)
      : self(s),
        node(n),
        name(std::move(nm)),
        request_type(req),
        response_type(resp),
        handler(std::move(h)) {}

  void write_reply(const void* response, const rtps::SampleIdentity& identity);
  /// Sends the held replies whose reader is matched now, or whose deadline passed.
  bool send_held_replies();

  void push(Request r) {
    {
      std::lock_guard lock(mutex);
      queue.push_back(std::move(r));
      queued.store(queue.size());
    }
    node.notify();
  }

  void on_data_available(dds::DataReader* r) override {
    while (true) {
      auto message = make_message(request_type);
      DdsSample sample{message.get(), nullptr};
      dds::SampleInfo info;
      const ReturnCode_t rc = r->take_next_sample(&sample, &info);
      const bool malformed = take_deserialization_failed();
      if (malformed) continue;  // consumed and discarded
      if (rc != ReturnCode_t::RETCODE_OK) break;
      if (!info.valid_data) continue;
      Request req;
      req.message = std::move(message);
      req.identity = info.sample_identity;
      // A ROS 2 client names its reply reader in the related identity; replies carry it back.
      if (info.related_sample_identity.writer_guid() != rtps::GUID_t::unknown()) {
        req.identity.writer_guid(info.related_sample_identity.writer_guid());
        req.names_reply_reader = true;
      }
      push(std::move(req));
    }
  }
};

ServiceBase::ServiceBase(Node& node, std::string name, const TypeOps& request_type,
                         const TypeOps& response_type, Handler handler)
    : impl_(std::make_unique<Impl>(*this, node, std::move(name), request_type, response_type,
                                   std::move(handler))) {
  if (!node.context().bus().add_service(impl_->name, this)) {
    throw std::invalid_argument("a service named '" + impl_->name +
                                "' already exists in this process");
  }
  impl_->registered = true;
  impl_->reply_readers.on_match = [impl = impl_.get()] {
    impl->match_seen.store(true);
    impl->node.notify();
  };
  impl_->pair.create(node, dds_request_topic(impl_->name), request_type,
                     dds_reply_topic(impl_->name), response_type, impl_.get(),
                     &impl_->reply_readers);
}

ServiceBase::~ServiceBase() {
  if (impl_->registered) impl_->node.context().bus().remove_service(impl_->name, this);
  impl_->pair.destroy();
}

bool ServiceBase::has_work() const {
  return impl_->queued.load() > 0 || impl_->match_seen.load();
}

void ServiceBase::Impl::write_reply(const void* response, const rtps::SampleIdentity& identity) {
  DdsSample sample{const_cast<void*>(response), nullptr};
  rtps::WriteParams params;
  params.related_sample_identity(identity);
  if (!pair.writer->write(&sample, params)) {
    node.logger().error("could not send the reply of service '{}'", name);
  }
}

bool ServiceBase::Impl::send_held_replies() {
  if (!match_seen.exchange(false)) return false;
  std::vector<HeldReply> ready;
  {
    std::lock_guard lock(mutex);
    const auto now = std::chrono::steady_clock::now();
    std::erase_if(held, [&](HeldReply& h) {
      const bool matched = reply_readers.contains(h.identity.writer_guid());
      if (!matched && now < h.deadline) return false;
      if (!matched) {
        node.logger().warn(
            "service '{}': the client's reply reader was not matched within {} s; "
            "replying anyway",
            name, kReplyMatchTimeout.count());
      }
      ready.push_back(std::move(h));
      return true;
    });
  }
  for (const auto& h : ready) write_reply(h.response.get(), h.identity);
  return true;
}

bool ServiceBase::execute() {
  const bool sent_held = impl_->send_held_replies();
  Impl::Request req;
  {
    std::lock_guard lock(impl_->mutex);
    if (impl_->queue.empty()) return sent_held;
    req = std::move(impl_->queue.front());
    impl_->queue.pop_front();
    impl_->queued.store(impl_->queue.size());
  }
  auto response = make_message(impl_->response_type);
  impl_->handler(req.message.get(), response.get());
  if (req.local_reply) {
    req.local_reply(std::move(response));
  } else if (impl_->pair.writer != nullptr) {
    if (req.names_reply_reader && !impl_->reply_readers.contains(req.identity.writer_guid())) {
      std::lock_guard lock(impl_->mutex);
      impl_->held.push_back({std::move(response), req.identity,
                             std::chrono::steady_clock::now() + Impl::kReplyMatchTimeout});
      // The match may have come between the check and now; look again on the next turn.
      impl_->match_seen.store(true);
      return true;
    }
    impl_->write_reply(response.get(), req.identity);
  }
  return true;
}

const std::string& ServiceBase::name() const {
  return impl_->name;
}

void ServiceBase::enqueue_local(std::shared_ptr<const void> request,
                                std::function<void(std::shared_ptr<const void>)> reply) {
  Impl::Request r;
  r.message = std::move(request);
  r.local_reply = std::move(reply);
  impl_->push(std::move(r));
}

// ---------------------------------------------------------------------------------------------
struct ClientBase::Impl : public dds::DataReaderListener {
  ClientBase& self;
  Node& node;
  std::shared_ptr<Context> context;
  std::string name;
  const TypeOps& request_type;
  const TypeOps& response_type;
  DdsPair pair;
  std::mutex mutex;
  std::map<std::uint64_t, ResponseCallback> pending;
  std::deque<std::pair<ResponseCallback, std::shared_ptr<const void>>> ready;
  std::atomic<std::size_t> ready_count{0};
  // In-process request ids live above the DDS sequence numbers.
  std::atomic<std::uint64_t> next_local_id{1ull << 62};
  // Shared with in-process servers' reply callbacks, which may outlive the client.
  std::shared_ptr<std::atomic<ClientBase*>> alive = std::make_shared<std::atomic<ClientBase*>>();

  Impl(ClientBase& c, Node& n, std::string nm, const TypeOps& req, const TypeOps& resp)
      : self(c),
        node(n),
        context(n.context_ptr()),
        name(std::move(nm)),
        request_type(req),
        response_type(resp) {}

  void on_data_available(dds::DataReader* r) override {
    while (true) {
      auto message = make_message(response_type);
      DdsSample sample{message.get(), nullptr};
      dds::SampleInfo info;
      const ReturnCode_t rc = r->take_next_sample(&sample, &info);
      const bool malformed = take_deserialization_failed();
      if (malformed) continue;  // consumed and discarded
      if (rc != ReturnCode_t::RETCODE_OK) break;
      if (!info.valid_data) continue;
      const auto& related = info.related_sample_identity.writer_guid();
      if (related != pair.reader->guid() && related != pair.writer->guid()) continue;
      self.deliver(sequence_number(info.related_sample_identity.sequence_number()),
                   std::move(message));
    }
  }
};

ClientBase::ClientBase(Node& node, std::string name, const TypeOps& request_type,
                       const TypeOps& response_type)
    : impl_(std::make_unique<Impl>(*this, node, std::move(name), request_type, response_type)) {
  impl_->alive->store(this);
  impl_->pair.create(node, dds_reply_topic(impl_->name), response_type,
                     dds_request_topic(impl_->name), request_type, impl_.get());
}

ClientBase::~ClientBase() {
  impl_->alive->store(nullptr);
  impl_->pair.destroy();
}

bool ClientBase::send(std::shared_ptr<const void> request, ResponseCallback callback) {
  Impl& c = *impl_;
  const std::uint64_t local_id = c.next_local_id.fetch_add(1);
  {
    std::lock_guard lock(c.mutex);
    c.pending.emplace(local_id, callback);
  }
  auto alive = c.alive;
  const bool local = c.context->bus().with_service(c.name, [&](ServiceBase& server) {
    server.enqueue_local(request, [alive, local_id](std::shared_ptr<const void> response) {
      if (ClientBase* client = alive->load()) client->deliver(local_id, std::move(response));
    });
  });
  if (local) return true;
  {
    std::lock_guard lock(c.mutex);
    c.pending.erase(local_id);
  }
  if (c.pair.writer == nullptr) return false;
  DdsSample sample{const_cast<void*>(request.get()), nullptr};
  rtps::WriteParams params;
  params.related_sample_identity().writer_guid(c.pair.reader->guid());
  std::lock_guard lock(c.mutex);  // the reply may arrive before write() returns
  if (!c.pair.writer->write(&sample, params)) return false;
  c.pending.emplace(sequence_number(params.sample_identity().sequence_number()),
                    std::move(callback));
  return true;
}

void ClientBase::deliver(std::uint64_t request_id, std::shared_ptr<const void> response) {
  Impl& c = *impl_;
  {
    std::lock_guard lock(c.mutex);
    auto it = c.pending.find(request_id);
    if (it == c.pending.end()) return;
    c.ready.emplace_back(std::move(it->second), std::move(response));
    c.pending.erase(it);
    c.ready_count.store(c.ready.size());
  }
  c.node.notify();
}

bool ClientBase::has_work() const {
  return impl_->ready_count.load() > 0;
}

bool ClientBase::execute() {
  std::pair<ResponseCallback, std::shared_ptr<const void>> item;
  {
    std::lock_guard lock(impl_->mutex);
    if (impl_->ready.empty()) return false;
    item = std::move(impl_->ready.front());
    impl_->ready.pop_front();
    impl_->ready_count.store(impl_->ready.size());
  }
  item.first(std::move(item.second));
  return true;
}

bool ClientBase::service_is_ready() const {
  return impl_->context->bus().has_service(impl_->name) || impl_->pair.matched();
}

void ClientBase::cancel_pending() {
  std::lock_guard lock(impl_->mutex);
  impl_->pending.clear();
}

const std::string& ClientBase::name() const {
  return impl_->name;
}

}  // namespace vantage::detail
