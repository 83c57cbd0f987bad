#include <vantage/generic_subscription.hpp>

#include <deque>
#include <mutex>
#include <stdexcept>

#include <vantage/names.hpp>
#include <vantage/node.hpp>

#include "dds_participant.hpp"

namespace vantage {

namespace dds = eprosima::fastdds::dds;

struct GenericSubscription::Impl : public dds::DataReaderListener {
  Node& node;
  Callback callback;
  detail::DdsParticipant* dds = nullptr;
  dds::DataReader* reader = nullptr;
  std::mutex mutex;
  std::deque<std::pair<std::shared_ptr<const std::vector<std::uint8_t>>, MessageInfo>> queue;
  std::size_t depth = 10;
  std::atomic<std::size_t> queued{0};
  std::atomic<std::uint64_t> received{0};

  Impl(Node& n, Callback cb) : node(n), callback(std::move(cb)) {}

  void on_data_available(dds::DataReader* r) override {
    while (true) {
      auto bytes = std::make_shared<std::vector<std::uint8_t>>();
      detail::DdsSample sample{nullptr, bytes.get()};
      dds::SampleInfo info;
      if (r->take_next_sample(&sample, &info) != ReturnCode_t::RETCODE_OK) break;
      if (!info.valid_data) continue;
      MessageInfo mi{Time::from_sec_nanosec(info.source_timestamp.seconds(),
                                            info.source_timestamp.nanosec()),
                     node.context().system_clock().now(), false};
      {
        std::lock_guard lock(mutex);
        if (queue.size() >= depth) queue.pop_front();
        queue.emplace_back(std::move(bytes), mi);
        queued.store(queue.size());
      }
      received.fetch_add(1);
      node.notify();
    }
  }
};

GenericSubscription::GenericSubscription(Node& node, const std::string& topic,
                                         const std::string& dds_type, const QoS& qos,
                                         Callback callback)
    : impl_(std::make_unique<Impl>(node, std::move(callback))) {
  impl_->dds = node.context().dds();
  if (impl_->dds == nullptr) throw std::runtime_error("DDS is unavailable");
  impl_->depth = qos.history == History::kKeepLast ? std::max<std::size_t>(1, qos.depth) : 100000;
  std::string error;
  dds::Topic* t = impl_->dds->topic(dds_topic_name(topic), dds_type, nullptr, &error);
  if (t == nullptr) throw std::runtime_error(error);
  const bool sharing = impl_->dds->type_support(dds_type)->is_bounded();
  impl_->reader = impl_->dds->subscriber()->create_datareader(
      t, impl_->dds->reader_qos(qos, sharing), impl_.get(), dds::StatusMask::data_available());
  if (impl_->reader == nullptr) throw std::runtime_error("cannot create a reader for " + topic);
}

GenericSubscription::~GenericSubscription() {
  impl_->reader->set_listener(nullptr);
  impl_->dds->subscriber()->delete_datareader(impl_->reader);
}

bool GenericSubscription::has_work() const { return impl_->queued.load() > 0; }

bool GenericSubscription::execute() {
  std::pair<std::shared_ptr<const std::vector<std::uint8_t>>, MessageInfo> item;
  {
    std::lock_guard lock(impl_->mutex);
    if (impl_->queue.empty()) return false;
    item = std::move(impl_->queue.front());
    impl_->queue.pop_front();
    impl_->queued.store(impl_->queue.size());
  }
  impl_->callback(std::move(item.first), item.second);
  return true;
}

std::uint64_t GenericSubscription::received_count() const { return impl_->received.load(); }

std::shared_ptr<GenericSubscription> create_generic_subscription(
    Node& node, const std::string& topic, const std::string& dds_type, const QoS& qos,
    GenericSubscription::Callback callback) {
  auto sub = std::make_shared<GenericSubscription>(node, node.resolve_topic(topic), dds_type, qos,
                                                   std::move(callback));
  node.add_waitable(sub);
  return sub;
}

}  // namespace vantage
