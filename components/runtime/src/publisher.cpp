#include <atomic>

#include <vantage/node.hpp>

#include "dds_participant.hpp"
#include "inprocess_bus.hpp"

namespace vantage::detail {

namespace dds = eprosima::fastdds::dds;

namespace {
std::atomic<std::uint64_t> g_next_publisher_id{1};
}

struct PublisherBase::Impl {
  Node& node;
  std::shared_ptr<Context> context;
  std::string topic;
  const TypeOps& type;
  QoS qos;
  std::uint64_t id = g_next_publisher_id.fetch_add(1);
  InProcessBus::Topic* local = nullptr;
  DdsParticipant* dds = nullptr;
  dds::DataWriter* writer = nullptr;
  std::string dds_topic;
  EndpointInfo endpoint;
  std::atomic<std::uint64_t> published{0};
  std::atomic<std::uint64_t> failed{0};
  // Remote subscriptions, recounted when the discovered graph changes.
  std::atomic<std::uint64_t> graph_version{~0ull};
  std::atomic<std::size_t> remote_readers{0};

  Impl(Node& n, std::string t, const TypeOps& ty, const QoS& q)
      : node(n), context(n.context_ptr()), topic(std::move(t)), type(ty), qos(q) {}

  std::size_t remote_subscriptions() {
    if (dds == nullptr) return 0;
    const std::uint64_t v = dds->graph().version();
    if (graph_version.load(std::memory_order_relaxed) != v) {
      remote_readers.store(dds->graph().remote_count(dds_topic, false));
      graph_version.store(v);
    }
    return remote_readers.load();
  }
};

PublisherBase::PublisherBase(Node& node, std::string topic, const TypeOps& type, const QoS& qos)
    : impl_(std::make_unique<Impl>(node, std::move(topic), type, qos)) {
  std::string error;
  impl_->local = node.context().bus().add_publisher(impl_->topic, type, qos, impl_->id, &error);
  if (impl_->local == nullptr) throw std::invalid_argument(error);
  impl_->dds = node.context().dds();
  if (impl_->dds != nullptr) {
    impl_->dds_topic = dds_topic_name(impl_->topic);
    dds::Topic* t =
        impl_->dds->topic(impl_->dds_topic, std::string(type.dds_type), &type, &error);
    if (t == nullptr) {
      node.logger().error("publisher on '{}' stays in this process: {}", impl_->topic, error);
    } else {
      const bool sharing = impl_->dds->type_support(std::string(type.dds_type))->is_bounded();
      impl_->writer =
          impl_->dds->publisher()->create_datawriter(t, impl_->dds->writer_qos(qos, sharing));
      if (impl_->writer == nullptr) {
        node.logger().error("could not create a DDS writer for '{}'", impl_->topic);
      } else {
        impl_->endpoint = {impl_->dds_topic, std::string(type.dds_type), true, true, qos,
                           guid_bytes(impl_->writer->guid())};
        impl_->dds->add_local_endpoint(impl_->endpoint);
      }
    }
  }
}

PublisherBase::~PublisherBase() {
  impl_->node.context().bus().remove_publisher(impl_->local, impl_->id);
  if (impl_->writer != nullptr) {
    // Give reliable subscribers the chance to receive what was just written.
    if (impl_->qos.reliability == Reliability::kReliable && impl_->remote_subscriptions() > 0) {
      impl_->writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(0, 200'000'000));
    }
    impl_->dds->remove_local_endpoint(impl_->endpoint);
    impl_->dds->publisher()->delete_datawriter(impl_->writer);
  }
}

void PublisherBase::publish(std::shared_ptr<const void> message) {
  Impl& p = *impl_;
  const Time now = p.context->system_clock().now();
  p.context->bus().publish(p.local, p.id, message, MessageInfo{now, now, true});
  p.published.fetch_add(1, std::memory_order_relaxed);
  if (p.writer != nullptr &&
      (p.qos.durability == Durability::kTransientLocal || p.remote_subscriptions() > 0)) {
    DdsSample sample{const_cast<void*>(message.get()), nullptr};
    if (!p.writer->write(&sample)) {
      if (p.failed.fetch_add(1) % 100 == 0) {
        p.node.logger().error("could not write a {} on '{}' to DDS (message larger than {} bytes?)",
                              p.type.ros_type, p.topic,
                              p.dds->type_support(std::string(p.type.dds_type))->m_typeSize);
      }
    } else if (p.type.serialized_size != nullptr && p.remote_subscriptions() > 0) {
      p.dds->count_written(p.topic, p.type.serialized_size(message.get()));
    }
  }
}

const std::string& PublisherBase::topic() const { return impl_->topic; }
const QoS& PublisherBase::qos() const { return impl_->qos; }
const TypeOps& PublisherBase::type() const { return impl_->type; }
std::uint64_t PublisherBase::published_count() const { return impl_->published.load(); }
std::uint64_t PublisherBase::failed_count() const { return impl_->failed.load(); }

std::size_t PublisherBase::subscription_count() const {
  return impl_->node.context().bus().subscription_count(impl_->local) +
         impl_->remote_subscriptions();
}

}  // namespace vantage::detail
