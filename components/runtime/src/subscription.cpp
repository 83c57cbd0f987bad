#include <atomic>
#include <deque>
#include <thread>

#include <vantage/node.hpp>

#include "dds_participant.hpp"
#include "inprocess_bus.hpp"

namespace vantage::detail {

namespace dds = eprosima::fastdds::dds;

namespace {
// True while this thread runs a DDS listener callback of a subscription. Fast DDS must not
// delete a reader from there (it deadlocks against another thread deleting a reader), so a
// subscription released in such a callback hands its reader to a thread of its own.
thread_local bool t_in_dds_callback = false;
}  // namespace

struct SubscriptionBase::Impl : public dds::DataReaderListener {
  // Cleared when the subscription is destroyed: the listener may outlive it (see the
  // destructor).
  std::atomic<SubscriptionBase*> owner;
  Node& node;
  std::shared_ptr<Context> context;
  std::string topic;
  const TypeOps& type;
  QoS qos;
  Callback callback;
  InProcessBus::Topic* local = nullptr;
  DdsParticipant* dds = nullptr;
  dds::DataReader* reader = nullptr;
  std::string dds_topic;
  EndpointInfo endpoint;

  mutable std::mutex queue_mutex;
  std::deque<std::pair<std::shared_ptr<const void>, MessageInfo>> queue;
  std::atomic<std::size_t> queued{0};
  std::atomic<std::uint64_t> received{0};
  std::atomic<std::uint64_t> rejected{0};
  std::atomic<std::uint64_t> dropped{0};

  Impl(SubscriptionBase& s, Node& n, std::string t, const TypeOps& ty, const QoS& q, Callback cb)
      : owner(&s), node(n), context(n.context_ptr()), topic(std::move(t)), type(ty), qos(q),
        callback(std::move(cb)) {}

  void on_data_available(dds::DataReader* r) override {
    t_in_dds_callback = true;
    struct Reset {
      ~Reset() { t_in_dds_callback = false; }
    } reset;
    while (SubscriptionBase* self = owner.load()) {
      void* message = type.create();
      DdsSample sample{message, nullptr};
      dds::SampleInfo info;
      const ReturnCode_t rc = r->take_next_sample(&sample, &info);
      const bool malformed = take_deserialization_failed();
      if (rc != ReturnCode_t::RETCODE_OK) {
        type.destroy(message);
        // Fast DDS reports a sample its type support could not deserialize as an error (the
        // sample is consumed); anything else means the history is empty.
        if (malformed) {
          self->count_rejected();
          continue;
        }
        break;
      }
      if (!info.valid_data || dds->is_local(info.sample_identity.writer_guid())) {
        // Samples of this process were already delivered in-process.
        type.destroy(message);
        continue;
      }
      if (malformed) {
        type.destroy(message);
        self->count_rejected();
        continue;
      }
      const Time source = Time::from_sec_nanosec(info.source_timestamp.seconds(),
                                                 info.source_timestamp.nanosec());
      std::shared_ptr<const void> shared(message,
                                         [destroy = type.destroy](const void* m) {
                                           destroy(const_cast<void*>(m));
                                         });
      self->enqueue(std::move(shared), MessageInfo{source, context->system_clock().now(), false});
    }
  }
};

SubscriptionBase::SubscriptionBase(Node& node, std::string topic, const TypeOps& type,
                                   const QoS& qos, Callback callback)
    : impl_(std::make_unique<Impl>(*this, node, std::move(topic), type, qos, std::move(callback))) {
  std::string error;
  impl_->dds = node.context().dds();
  if (impl_->dds != nullptr) {
    impl_->dds_topic = dds_topic_name(impl_->topic);
    dds::Topic* t = impl_->dds->topic(impl_->dds_topic, std::string(type.dds_type), &type, &error);
    if (t == nullptr) {
      node.logger().error("subscription to '{}' stays in this process: {}", impl_->topic, error);
    } else {
      const bool sharing = impl_->dds->type_support(std::string(type.dds_type))->is_bounded();
      impl_->reader = impl_->dds->subscriber()->create_datareader(
          t, impl_->dds->reader_qos(qos, sharing), impl_.get(),
          dds::StatusMask::data_available());
      if (impl_->reader == nullptr) {
        node.logger().error("could not create a DDS reader for '{}'", impl_->topic);
      } else {
        impl_->endpoint = {impl_->dds_topic, std::string(type.dds_type), false, true, qos,
                           guid_bytes(impl_->reader->guid())};
        impl_->dds->add_local_endpoint(impl_->endpoint);
      }
    }
  }
  impl_->local = node.context().bus().add_subscription(impl_->topic, type, this, &error);
  if (impl_->local == nullptr) throw std::invalid_argument(error);
}

SubscriptionBase::~SubscriptionBase() {
  impl_->node.context().bus().remove_subscription(impl_->local, this);
  impl_->owner.store(nullptr);
  if (impl_->reader == nullptr) return;
  impl_->dds->remove_local_endpoint(impl_->endpoint);
  auto release = [](Impl& impl) {
    impl.reader->set_listener(nullptr);
    impl.dds->subscriber()->delete_datareader(impl.reader);
  };
  if (t_in_dds_callback) {
    // The listener (impl_) stays alive until the reader is gone; it holds the context, which
    // keeps the participant alive.
    std::thread([release, impl = std::move(impl_)]() { release(*impl); }).detach();
    return;
  }
  release(*impl_);
}

void SubscriptionBase::enqueue(std::shared_ptr<const void> message, const MessageInfo& info) {
  Impl& s = *impl_;
  {
    std::lock_guard lock(s.queue_mutex);
    if (s.qos.history == History::kKeepLast && s.queue.size() >= std::max<std::size_t>(1, s.qos.depth)) {
      s.queue.pop_front();
      s.dropped.fetch_add(1, std::memory_order_relaxed);
    }
    s.queue.emplace_back(std::move(message), info);
    s.queued.store(s.queue.size(), std::memory_order_release);
  }
  s.received.fetch_add(1, std::memory_order_relaxed);
  if (info.from_intra_process) {
    s.node.notify();
  } else {
    s.node.deliver_from_transport(*this);
  }
}

void SubscriptionBase::count_rejected() {
  const std::uint64_t n = impl_->rejected.fetch_add(1) + 1;
  if (n == 1 || n % 1000 == 0) {
    impl_->node.logger().warn("discarded {} malformed sample(s) on '{}' ({})", n, impl_->topic,
                              impl_->type.ros_type);
  }
}

bool SubscriptionBase::has_work() const { return impl_->queued.load(std::memory_order_acquire) > 0; }

bool SubscriptionBase::execute() {
  std::pair<std::shared_ptr<const void>, MessageInfo> item;
  {
    std::lock_guard lock(impl_->queue_mutex);
    if (impl_->queue.empty()) return false;
    item = std::move(impl_->queue.front());
    impl_->queue.pop_front();
    impl_->queued.store(impl_->queue.size(), std::memory_order_release);
  }
  impl_->callback(std::move(item.first), item.second);
  return true;
}

const std::string& SubscriptionBase::topic() const { return impl_->topic; }
const QoS& SubscriptionBase::qos() const { return impl_->qos; }
const TypeOps& SubscriptionBase::type() const { return impl_->type; }
Node& SubscriptionBase::node() const { return impl_->node; }
std::uint64_t SubscriptionBase::received_count() const { return impl_->received.load(); }
std::uint64_t SubscriptionBase::rejected_count() const { return impl_->rejected.load(); }
std::uint64_t SubscriptionBase::dropped_count() const { return impl_->dropped.load(); }

std::size_t SubscriptionBase::publisher_count() const {
  std::size_t n = impl_->node.context().bus().publisher_count(impl_->local);
  if (impl_->dds != nullptr) n += impl_->dds->graph().remote_count(impl_->dds_topic, true);
  return n;
}

}  // namespace vantage::detail
