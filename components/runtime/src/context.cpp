#include <vantage/context.hpp>

#include <cstdlib>
#include <stdexcept>
#include <string>

#include <rosgraph_msgs/msg/clock.hpp>

#include <vantage/logging.hpp>

#include "dds_participant.hpp"
#include "inprocess_bus.hpp"

namespace vantage {

namespace detail {

namespace dds = eprosima::fastdds::dds;

// Feeds the simulated clock from /clock: in-process publications through a bus tap, other
// processes' through a DDS reader.
class ClockFeed : public dds::DataReaderListener {
 public:
  explicit ClockFeed(Context& context) : context_(context) {
    context.bus().add_tap("/clock", [this](const std::shared_ptr<const void>& m) {
      apply(*static_cast<const rosgraph_msgs::msg::Clock*>(m.get()));
    });
    dds_ = context.dds();
    if (dds_ == nullptr) return;
    const TypeOps& ops = type_ops<rosgraph_msgs::msg::Clock>();
    std::string error;
    dds::Topic* topic = dds_->topic("rt/clock", std::string(ops.dds_type), &ops, &error);
    if (topic == nullptr) return;
    reader_ = dds_->subscriber()->create_datareader(
        topic, dds_->reader_qos(QoS::default_qos().best_effort(), false), this,
        dds::StatusMask::data_available());
  }
  ~ClockFeed() override {
    if (reader_ != nullptr) {
      reader_->set_listener(nullptr);
      dds_->subscriber()->delete_datareader(reader_);
    }
  }

  void on_data_available(dds::DataReader* r) override {
    rosgraph_msgs::msg::Clock clock;
    DdsSample sample{&clock, nullptr};
    dds::SampleInfo info;
    while (true) {
      const ReturnCode_t rc = r->take_next_sample(&sample, &info);
      if (take_deserialization_failed()) continue;  // consumed and discarded
      if (rc != ReturnCode_t::RETCODE_OK) break;
      if (!info.valid_data || dds_->is_local(info.sample_identity.writer_guid())) continue;
      apply(clock);
    }
  }

 private:
  void apply(const rosgraph_msgs::msg::Clock& c) {
    context_.sim_clock().set_time(Time::from_sec_nanosec(c.clock().sec(), c.clock().nanosec()));
  }

  Context& context_;
  DdsParticipant* dds_ = nullptr;
  dds::DataReader* reader_ = nullptr;
};

}  // namespace detail

namespace {

int domain_from_environment() {
  const char* env = std::getenv("ROS_DOMAIN_ID");
  if (env == nullptr || *env == '\0') return 0;
  char* end = nullptr;
  const long v = std::strtol(env, &end, 10);
  if (*end != '\0' || v < 0 || v > 232) {
    throw std::invalid_argument(std::string("ROS_DOMAIN_ID='") + env +
                                "' is not a DDS domain id (an integer from 0 to 232)");
  }
  return static_cast<int>(v);
}

}  // namespace

std::shared_ptr<Context> Context::create(ContextOptions options) {
  return std::shared_ptr<Context>(new Context(std::move(options)));
}

std::shared_ptr<Context> Context::default_context() {
  static std::shared_ptr<Context> context = create();
  return context;
}

Context::Context(ContextOptions options) : options_(std::move(options)) {
  domain_id_ = options_.domain_id >= 0 ? options_.domain_id : domain_from_environment();
  if (options_.localhost_only) {
    localhost_only_ = *options_.localhost_only;
  } else {
    const char* env = std::getenv("ROS_LOCALHOST_ONLY");
    localhost_only_ = env != nullptr && std::string(env) == "1";
  }
  bus_ = std::make_unique<detail::InProcessBus>();
}

Context::~Context() {
  clock_feed_.reset();
  dds_.reset();
}

bool Context::ok() const {
  std::lock_guard lock(mutex_);
  return ok_;
}

void Context::shutdown() {
  std::vector<std::function<void()>> callbacks;
  std::vector<WakeSignal*> signals;
  {
    std::lock_guard lock(mutex_);
    if (!ok_) return;
    ok_ = false;
    callbacks.swap(shutdown_callbacks_);
    signals = shutdown_signals_;
  }
  for (auto* s : signals) s->notify();
  for (auto& c : callbacks) c();
}

void Context::on_shutdown(std::function<void()> callback) {
  std::lock_guard lock(mutex_);
  shutdown_callbacks_.push_back(std::move(callback));
}

void Context::add_shutdown_signal(WakeSignal* signal) {
  std::lock_guard lock(mutex_);
  shutdown_signals_.push_back(signal);
}

void Context::remove_shutdown_signal(WakeSignal* signal) {
  std::lock_guard lock(mutex_);
  std::erase(shutdown_signals_, signal);
}

Clock& Context::sim_clock() {
  std::call_once(clock_feed_once_, [this] { clock_feed_ = std::make_unique<detail::ClockFeed>(*this); });
  return sim_clock_;
}

detail::DdsParticipant* Context::dds() {
  if (!options_.enable_dds) return nullptr;
  std::call_once(dds_once_, [this] {
    std::string error;
    dds_ = detail::DdsParticipant::create(domain_id_, localhost_only_, options_.shared_memory,
                                          options_.participant_lease_s, options_.participant_name,
                                          &error);
    if (!dds_) {
      make_logger("vantage")->error("DDS is unavailable, nodes stay in this process: {}", error);
    }
  });
  return dds_.get();
}

}  // namespace vantage
