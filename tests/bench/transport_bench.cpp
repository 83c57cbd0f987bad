// Transport benchmark: one-way latency (round trip / 2) and throughput of sensor_msgs/Image
// samples of 64 B, 900 KB (640x480 RGB) and 4 MB of pixel data:
//  - in process (one executor, and two executors on two threads),
//  - across processes through the vantage API,
//  - across processes with raw Fast DDS (fastddsgen's type support, same transports),
// measured side by side in one run. The echo peers are this binary started again with
// --echo-vantage or --echo-raw; they stop with the benchmark.
//
//   build/bin/vantage_bench_transport [--benchmark_filter=...]

#include <signal.h>
#include <spawn.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstring>
#include <thread>

#include <benchmark/benchmark.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <sensor_msgs/msg/ImagePubSubTypes.h>
#include <sensor_msgs/msg/image.hpp>

#include <vantage/executor.hpp>
#include <vantage/node.hpp>

extern char** environ;

namespace {

using sensor_msgs::msg::Image;
namespace dds = eprosima::fastdds::dds;

constexpr const char* kDomain = "87";
const std::vector<std::int64_t> kSizes = {64, 640 * 480 * 3, 4 * 1024 * 1024};

std::shared_ptr<Image> make_image(std::size_t bytes) {
  auto img = std::make_shared<Image>();
  img->encoding("mono8");
  img->width(static_cast<std::uint32_t>(bytes));
  img->height(1);
  img->step(static_cast<std::uint32_t>(bytes));
  img->data(std::vector<std::uint8_t>(bytes, 7));
  return img;
}

vantage::QoS bench_qos() { return vantage::QoS::default_qos().keep_last(2); }

// ---------------------------------------------------------------------------------------------
// Echo peers (child processes).

std::atomic<bool> g_stop{false};

int echo_vantage() {
  auto context = vantage::Context::create();
  vantage::NodeOptions o;
  o.context = context;
  o.start_parameter_services = false;
  vantage::Node node("bench_echo", o);
  auto pong = node.create_publisher<Image>("/bench/pong", bench_qos());
  auto ping = node.create_subscription<Image>(
      "/bench/ping", bench_qos(), [&](std::shared_ptr<const Image> m) { pong->publish(std::move(m)); });
  vantage::SingleThreadedExecutor executor(context);
  executor.add_node(node);
  std::thread watcher([&] {
    while (!g_stop.load()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    executor.cancel();
  });
  executor.spin();
  watcher.join();
  return 0;
}

dds::DomainParticipant* raw_participant() {
  dds::DomainParticipantQos q = dds::PARTICIPANT_QOS_DEFAULT;
  // The same transports vantage uses (a shared-memory segment that holds large frames), so
  // the comparison is about the layers above.
  q.transport().use_builtin_transports = false;
  auto shm = std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>();
  shm->segment_size(32u * 1024 * 1024);
  q.transport().user_transports.push_back(shm);
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList.emplace_back("127.0.0.1");
  q.transport().user_transports.push_back(udp);
  q.wire_protocol().builtin.discovery_config.leaseDuration_announcementperiod =
      eprosima::fastrtps::Duration_t(0, 500'000'000);
  return dds::DomainParticipantFactory::get_instance()->create_participant(std::atoi(kDomain), q);
}

dds::DataWriterQos raw_writer_qos(dds::Publisher* p) {
  dds::DataWriterQos w = p->get_default_datawriter_qos();
  w.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
  w.history().depth = 2;
  w.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  w.publish_mode().kind = dds::SYNCHRONOUS_PUBLISH_MODE;
  return w;
}

dds::DataReaderQos raw_reader_qos(dds::Subscriber* s) {
  dds::DataReaderQos r = s->get_default_datareader_qos();
  r.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
  r.history().depth = 2;
  r.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  return r;
}

struct RawEndpoints {
  dds::DomainParticipant* participant = nullptr;
  dds::Publisher* publisher = nullptr;
  dds::Subscriber* subscriber = nullptr;
  dds::DataWriter* writer = nullptr;
  dds::DataReader* reader = nullptr;

  void open(const char* write_topic, const char* read_topic, dds::DataReaderListener* listener) {
    participant = raw_participant();
    dds::TypeSupport type(new sensor_msgs::msg::dds_::Image_PubSubType());
    type.register_type(participant);
    publisher = participant->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
    subscriber = participant->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
    auto* wt = participant->create_topic(write_topic, type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
    auto* rt = participant->create_topic(read_topic, type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
    writer = publisher->create_datawriter(wt, raw_writer_qos(publisher));
    reader = subscriber->create_datareader(rt, raw_reader_qos(subscriber), listener);
  }
  void close() {
    reader->set_listener(nullptr);
    participant->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant);
  }
  bool matched() const {
    dds::PublicationMatchedStatus p;
    dds::SubscriptionMatchedStatus s;
    writer->get_publication_matched_status(p);
    reader->get_subscription_matched_status(s);
    return p.current_count > 0 && s.current_count > 0;
  }
};

class RawEcho : public dds::DataReaderListener {
 public:
  dds::DataWriter* writer = nullptr;
  void on_data_available(dds::DataReader* reader) override {
    dds::SampleInfo info;
    while (reader->take_next_sample(&image_, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) writer->write(&image_);
    }
  }

 private:
  Image image_;
};

int echo_raw() {
  RawEcho echo;
  RawEndpoints raw;
  raw.open("rt/bench_raw/pong", "rt/bench_raw/ping", &echo);
  echo.writer = raw.writer;
  while (!g_stop.load()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  raw.close();
  return 0;
}

// ---------------------------------------------------------------------------------------------
// The parent side.

class Peer {
 public:
  explicit Peer(const char* mode) {
    char self[4096];
    const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
    self[n > 0 ? n : 0] = '\0';
    char* argv[] = {self, const_cast<char*>(mode), nullptr};
    posix_spawn(&pid_, self, nullptr, nullptr, argv, environ);
  }
  ~Peer() {
    kill(pid_, SIGTERM);
    int status = 0;
    waitpid(pid_, &status, 0);
  }

 private:
  pid_t pid_ = 0;
};

struct VantageSide {
  std::shared_ptr<vantage::Context> context = vantage::Context::create();
  std::unique_ptr<vantage::Node> node;
  std::shared_ptr<vantage::Publisher<Image>> ping;
  std::shared_ptr<vantage::Subscription<Image>> pong;
  std::unique_ptr<vantage::SingleThreadedExecutor> executor;
  std::atomic<std::uint64_t> received{0};

  explicit VantageSide(const std::string& ping_topic, const std::string& pong_topic) {
    vantage::NodeOptions o;
    o.context = context;
    o.start_parameter_services = false;
    node = std::make_unique<vantage::Node>("bench_client", o);
    ping = node->create_publisher<Image>(ping_topic, bench_qos());
    pong = node->create_subscription<Image>(pong_topic, bench_qos(),
                                            [this](std::shared_ptr<const Image>) { ++received; });
    executor = std::make_unique<vantage::SingleThreadedExecutor>(context);
    executor->add_node(*node);
  }
  ~VantageSide() { executor->remove_node(*node); }

  bool round_trip(const std::shared_ptr<const Image>& img) {
    const std::uint64_t before = received.load();
    ping->publish(img);
    return executor->spin_until([&] { return received.load() > before; }, std::chrono::seconds(5));
  }
};

void wait_for_peer(VantageSide& side, const std::shared_ptr<const Image>& img) {
  // Discovery, then a few warm-up round trips.
  for (int i = 0; i < 200 && side.ping->subscription_count() == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  for (int i = 0; i < 200; ++i) {
    if (side.round_trip(img)) break;
  }
  for (int i = 0; i < 5; ++i) side.round_trip(img);
}

void BM_CrossProcessVantage(benchmark::State& state) {
  Peer peer("--echo-vantage");
  VantageSide side("/bench/ping", "/bench/pong");
  auto img = make_image(static_cast<std::size_t>(state.range(0)));
  wait_for_peer(side, img);
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    if (!side.round_trip(img)) {
      state.SkipWithError("no answer from the echo peer");
      break;
    }
    state.SetIterationTime(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / 2);
  }
  state.SetBytesProcessed(state.iterations() * state.range(0));
}

class RawClient : public dds::DataReaderListener {
 public:
  void on_data_available(dds::DataReader* reader) override {
    dds::SampleInfo info;
    while (reader->take_next_sample(&image_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      {
        std::lock_guard lock(m);
        ++received;
      }
      cv.notify_one();
    }
  }
  /// Writes one sample and waits for its echo.
  bool round_trip(dds::DataWriter* writer, const Image& img) {
    std::unique_lock lock(m);
    const std::uint64_t before = received;
    lock.unlock();
    writer->write(const_cast<Image*>(&img));
    lock.lock();
    return cv.wait_for(lock, std::chrono::seconds(5), [&] { return received > before; });
  }

  std::mutex m;
  std::condition_variable cv;
  std::uint64_t received = 0;

 private:
  Image image_;
};

void BM_CrossProcessRawFastDds(benchmark::State& state) {
  Peer peer("--echo-raw");
  RawClient client;
  RawEndpoints raw;
  raw.open("rt/bench_raw/ping", "rt/bench_raw/pong", &client);
  auto img = make_image(static_cast<std::size_t>(state.range(0)));
  auto round_trip = [&]() { return client.round_trip(raw.writer, *img); };
  for (int i = 0; i < 200 && !raw.matched(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  for (int i = 0; i < 200; ++i) {
    if (round_trip()) break;
  }
  for (int i = 0; i < 5; ++i) round_trip();
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    if (!round_trip()) {
      state.SkipWithError("no answer from the echo peer");
      break;
    }
    state.SetIterationTime(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / 2);
  }
  state.SetBytesProcessed(state.iterations() * state.range(0));
  raw.close();
}

// One executor: publish, then the executor delivers the shared pointer to the callback.
void BM_InProcessSameExecutor(benchmark::State& state) {
  vantage::ContextOptions co;
  co.enable_dds = false;
  auto context = vantage::Context::create(co);
  vantage::NodeOptions o;
  o.context = context;
  o.start_parameter_services = false;
  vantage::Node node("bench_inproc", o);
  std::uint64_t received = 0;
  const Image* last = nullptr;
  auto sub = node.create_subscription<Image>("/bench/in", bench_qos(), [&](std::shared_ptr<const Image> m) {
    ++received;
    last = m.get();
  });
  auto pub = node.create_publisher<Image>("/bench/in", bench_qos());
  vantage::SingleThreadedExecutor executor(context);
  executor.add_node(node);
  std::shared_ptr<const Image> img = make_image(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) {
    pub->publish(img);
    executor.spin_some();
  }
  if (last != img.get() || received != static_cast<std::uint64_t>(state.iterations())) state.SkipWithError("not delivered by pointer");
  state.SetBytesProcessed(state.iterations() * state.range(0));
}

// Two executors on two threads: ping-pong, one-way = round trip / 2 (includes thread wake-ups).
void BM_InProcessCrossThread(benchmark::State& state) {
  vantage::ContextOptions co;
  co.enable_dds = false;
  auto context = vantage::Context::create(co);
  vantage::NodeOptions o;
  o.context = context;
  o.start_parameter_services = false;
  vantage::Node echo("bench_echo_thread", o);
  auto pong = echo.create_publisher<Image>("/bench/pong_t", bench_qos());
  auto ping_sub = echo.create_subscription<Image>("/bench/ping_t", bench_qos(),
                                                  [&](std::shared_ptr<const Image> m) { pong->publish(std::move(m)); });
  vantage::SingleThreadedExecutor echo_executor(context);
  echo_executor.add_node(echo);
  std::thread echo_thread([&] { echo_executor.spin(); });
  vantage::Node client("bench_client_thread", o);
  std::atomic<std::uint64_t> received{0};
  auto ping = client.create_publisher<Image>("/bench/ping_t", bench_qos());
  auto pong_sub = client.create_subscription<Image>("/bench/pong_t", bench_qos(),
                                                    [&](std::shared_ptr<const Image>) { ++received; });
  vantage::SingleThreadedExecutor executor(context);
  executor.add_node(client);
  std::shared_ptr<const Image> img = make_image(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::uint64_t before = received.load();
    ping->publish(img);
    executor.spin_until([&] { return received.load() > before; }, std::chrono::seconds(5));
    state.SetIterationTime(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / 2);
  }
  echo_executor.cancel();
  echo_thread.join();
  executor.remove_node(client);
  echo_executor.remove_node(echo);
}

// Throughput across processes: a stream of samples, each acknowledged by the echo, as fast as
// the transport allows with two samples in flight.
void BM_CrossProcessVantageStream(benchmark::State& state) {
  Peer peer("--echo-vantage");
  VantageSide side("/bench/ping", "/bench/pong");
  auto img = make_image(static_cast<std::size_t>(state.range(0)));
  wait_for_peer(side, img);
  std::uint64_t sent = 0;
  for (auto _ : state) {
    side.ping->publish(img);
    ++sent;
    if (sent > side.received.load() + 1) {
      side.executor->spin_until([&] { return sent <= side.received.load() + 1; }, std::chrono::seconds(5));
    }
    side.executor->spin_some();
  }
  side.executor->spin_until([&] { return side.received.load() >= sent; }, std::chrono::seconds(5));
  state.SetBytesProcessed(static_cast<std::int64_t>(side.received.load()) * state.range(0));
  state.counters["msgs_per_s"] = benchmark::Counter(static_cast<double>(side.received.load()), benchmark::Counter::kIsRate);
}

// The comparison the targets are about: both echo peers run at once and every iteration makes
// one round trip through vantage and one through raw Fast DDS, so both see the same machine
// load; the medians of the one-way latencies and their ratio are reported.
void BM_CrossProcessVantageVsRaw(benchmark::State& state) {
  Peer vantage_peer("--echo-vantage");
  Peer raw_peer("--echo-raw");
  VantageSide side("/bench/ping", "/bench/pong");
  RawClient client;
  RawEndpoints raw;
  raw.open("rt/bench_raw/ping", "rt/bench_raw/pong", &client);
  auto img = make_image(static_cast<std::size_t>(state.range(0)));
  auto raw_round_trip = [&]() { return client.round_trip(raw.writer, *img); };
  wait_for_peer(side, img);
  for (int i = 0; i < 200 && !raw.matched(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  for (int i = 0; i < 200; ++i) {
    if (raw_round_trip()) break;
  }
  std::vector<double> ours, theirs;
  for (auto _ : state) {
    auto t0 = std::chrono::steady_clock::now();
    const bool ok_ours = side.round_trip(img);
    auto t1 = std::chrono::steady_clock::now();
    const bool ok_raw = raw_round_trip();
    auto t2 = std::chrono::steady_clock::now();
    if (!ok_ours || !ok_raw) {
      state.SkipWithError("no answer from an echo peer");
      break;
    }
    ours.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count() / 2);
    theirs.push_back(std::chrono::duration<double, std::micro>(t2 - t1).count() / 2);
  }
  auto median = [](std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  const double m_ours = median(ours), m_raw = median(theirs);
  state.counters["vantage_us"] = m_ours;
  state.counters["raw_fastdds_us"] = m_raw;
  state.counters["ratio"] = m_raw > 0 ? m_ours / m_raw : 0;
  raw.close();
}

void sizes(benchmark::internal::Benchmark* b) {
  for (auto s : kSizes) b->Arg(s);
}

BENCHMARK(BM_InProcessSameExecutor)->Apply(sizes);
BENCHMARK(BM_InProcessCrossThread)->Apply(sizes)->UseManualTime();
BENCHMARK(BM_CrossProcessRawFastDds)->Apply(sizes)->UseManualTime()->MinTime(2.0);
BENCHMARK(BM_CrossProcessVantage)->Apply(sizes)->UseManualTime()->MinTime(2.0);
BENCHMARK(BM_CrossProcessVantageStream)->Apply(sizes)->MinTime(2.0);
BENCHMARK(BM_CrossProcessVantageVsRaw)->Apply(sizes)->MinTime(4.0);

}  // namespace

int main(int argc, char** argv) {
  setenv("ROS_DOMAIN_ID", kDomain, 1);
  setenv("ROS_LOCALHOST_ONLY", "1", 1);
  if (argc > 1 && (std::strcmp(argv[1], "--echo-vantage") == 0 || std::strcmp(argv[1], "--echo-raw") == 0)) {
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    signal(SIGTERM, [](int) { g_stop.store(true); });
    return std::strcmp(argv[1], "--echo-vantage") == 0 ? echo_vantage() : echo_raw();
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
