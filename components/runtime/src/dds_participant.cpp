#include "dds_participant.hpp"

#include <algorithm>
#include <cstring>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/rtps/builtin/data/ReaderProxyData.h>
#include <fastrtps/rtps/builtin/data/WriterProxyData.h>

namespace vantage::detail {

namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;

namespace {
thread_local bool t_deserialization_failed = false;

constexpr std::uint32_t kShmSegmentBytes = 32u * 1024 * 1024;
constexpr std::uint32_t kSocketBufferBytes = 4u * 1024 * 1024;
}  // namespace

bool take_deserialization_failed() {
  const bool failed = t_deserialization_failed;
  t_deserialization_failed = false;
  return failed;
}

std::size_t data_sharing_bound(std::string_view ros_type) {
  static const std::map<std::string_view, std::size_t> bounds = {
      {"sensor_msgs/msg/Image", 8u << 20},
      {"sensor_msgs/msg/CompressedImage", 8u << 20},
      {"sensor_msgs/msg/PointCloud2", 32u << 20},
      {"vantage_msgs/msg/Panorama", 32u << 20},
  };
  const auto it = bounds.find(ros_type);
  return it == bounds.end() ? 0 : it->second;
}

std::array<std::uint8_t, 16> guid_bytes(const rtps::GUID_t& guid) {
  std::array<std::uint8_t, 16> out{};
  std::memcpy(out.data(), guid.guidPrefix.value, 12);
  std::memcpy(out.data() + 12, guid.entityId.value, 4);
  return out;
}

QoS qos_from_dds(const dds::ReliabilityQosPolicy& reliability,
                 const dds::DurabilityQosPolicy& durability) {
  QoS q;
  q.reliability = reliability.kind == dds::RELIABLE_RELIABILITY_QOS ? Reliability::kReliable
                                                                     : Reliability::kBestEffort;
  q.durability = durability.kind == dds::VOLATILE_DURABILITY_QOS ? Durability::kVolatile
                                                                  : Durability::kTransientLocal;
  return q;
}

// ---------------------------------------------------------------------------------------------
ErasedTypeSupport::ErasedTypeSupport(std::string dds_type, const TypeOps* ops, std::size_t bound)
    : ops_(ops), bound_(bound) {
  setName(dds_type.c_str());
  m_isGetKeyDefined = false;
  if (bound > 0) {
    m_typeSize = static_cast<std::uint32_t>(bound);
  } else if (ops != nullptr) {
    m_typeSize = static_cast<std::uint32_t>(ops->max_serialized_size);
  } else {
    m_typeSize = 4096;
  }
}

bool ErasedTypeSupport::serialize(void* data, rtps::SerializedPayload_t* payload) {
  auto* sample = static_cast<DdsSample*>(data);
  if (sample->raw != nullptr) {
    if (sample->raw->size() < 4 || sample->raw->size() > payload->max_size) return false;
    std::memcpy(payload->data, sample->raw->data(), sample->raw->size());
    payload->length = static_cast<std::uint32_t>(sample->raw->size());
    payload->encapsulation = sample->raw->at(1) == 0x01 ? CDR_LE : CDR_BE;
    return true;
  }
  const TypeOps* ops = ops_.load();
  if (ops == nullptr || sample->message == nullptr) return false;
  std::size_t length = 0;
  if (!ops->serialize(sample->message, payload->data, payload->max_size, &length)) return false;
  payload->length = static_cast<std::uint32_t>(length);
  payload->encapsulation = CDR_LE;
  return true;
}

bool ErasedTypeSupport::deserialize(rtps::SerializedPayload_t* payload, void* data) {
  auto* sample = static_cast<DdsSample*>(data);
  if (sample->raw != nullptr) {
    sample->raw->assign(payload->data, payload->data + payload->length);
    return true;
  }
  const TypeOps* ops = ops_.load();
  if (ops == nullptr || sample->message == nullptr ||
      !ops->deserialize(payload->data, payload->length, sample->message)) {
    t_deserialization_failed = true;
    return false;
  }
  return true;
}

std::function<uint32_t()> ErasedTypeSupport::getSerializedSizeProvider(void* data) {
  return [this, data]() -> uint32_t {
    auto* sample = static_cast<DdsSample*>(data);
    if (sample->raw != nullptr) return static_cast<uint32_t>(sample->raw->size());
    const TypeOps* ops = ops_.load();
    if (ops == nullptr || sample->message == nullptr) return 4;
    return static_cast<uint32_t>(ops->serialized_size(sample->message));
  };
}

void* ErasedTypeSupport::createData() { return new DdsSample(); }
void ErasedTypeSupport::deleteData(void* data) { delete static_cast<DdsSample*>(data); }
bool ErasedTypeSupport::getKey(void*, rtps::InstanceHandle_t*, bool) { return false; }

// ---------------------------------------------------------------------------------------------
void GraphCache::update(const EndpointInfo& info, bool removed) {
  {
    std::lock_guard lock(mutex_);
    if (removed) {
      endpoints_.erase(info.guid);
    } else {
      endpoints_[info.guid] = info;
    }
  }
  version_.fetch_add(1);
}

void GraphCache::remove_participant(const std::array<std::uint8_t, 12>& prefix) {
  {
    std::lock_guard lock(mutex_);
    for (auto it = endpoints_.begin(); it != endpoints_.end();) {
      if (std::memcmp(it->first.data(), prefix.data(), 12) == 0) {
        it = endpoints_.erase(it);
      } else {
        ++it;
      }
    }
  }
  version_.fetch_add(1);
}

std::vector<EndpointInfo> GraphCache::endpoints() const {
  std::lock_guard lock(mutex_);
  std::vector<EndpointInfo> out;
  out.reserve(endpoints_.size());
  for (const auto& [guid, info] : endpoints_) out.push_back(info);
  return out;
}

std::size_t GraphCache::remote_count(const std::string& topic, bool writers) const {
  std::lock_guard lock(mutex_);
  std::size_t n = 0;
  for (const auto& [guid, info] : endpoints_) {
    if (!info.local && info.is_writer == writers && info.topic == topic) ++n;
  }
  return n;
}

// ---------------------------------------------------------------------------------------------
std::unique_ptr<DdsParticipant> DdsParticipant::create(int domain_id, bool localhost_only,
                                                       bool shared_memory, double lease_s,
                                                       const std::string& name,
                                                       std::string* error) {
  auto* factory = dds::DomainParticipantFactory::get_instance();
  // Honour XML profiles (FASTRTPS_DEFAULT_PROFILES_FILE) as rmw_fastrtps does; the settings
  // below are the project's defaults on top of them.
  factory->load_profiles();
  dds::DomainParticipantQos pqos;
  factory->get_default_participant_qos(pqos);
  pqos.name(name);
  const std::string enclave = "enclave=/;";
  pqos.user_data().setValue(std::vector<rtps::octet>(enclave.begin(), enclave.end()));

  // Discovery that holds up on a lossy link: fast initial announcements, a short period.
  auto& discovery = pqos.wire_protocol().builtin.discovery_config;
  discovery.leaseDuration = eprosima::fastrtps::Duration_t(lease_s);
  discovery.leaseDuration_announcementperiod =
      eprosima::fastrtps::Duration_t(std::min(0.5, lease_s / 10.0));
  discovery.initial_announcements.count = 20;
  discovery.initial_announcements.period = eprosima::fastrtps::Duration_t(0, 50'000'000);

  // Shared memory with a segment large enough for camera frames (the default 512 KB segment
  // is smaller than one 640x480 RGB image), then UDP.
  pqos.transport().use_builtin_transports = false;
  if (shared_memory) {
    auto shm = std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>();
    shm->segment_size(kShmSegmentBytes);
    pqos.transport().user_transports.push_back(shm);
  }
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->sendBufferSize = kSocketBufferBytes;
  udp->receiveBufferSize = kSocketBufferBytes;
  if (localhost_only) udp->interfaceWhiteList.emplace_back("127.0.0.1");
  pqos.transport().user_transports.push_back(udp);
  pqos.transport().send_socket_buffer_size = kSocketBufferBytes;
  pqos.transport().listen_socket_buffer_size = kSocketBufferBytes;

  std::unique_ptr<DdsParticipant> self(new DdsParticipant());
  dds::StatusMask mask = dds::StatusMask::none();
  self->participant_ = factory->create_participant(domain_id, pqos, self.get(), mask);
  if (self->participant_ == nullptr) {
    *error = "could not create a DDS participant on domain " + std::to_string(domain_id);
    return nullptr;
  }
  self->publisher_ = self->participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  self->subscriber_ = self->participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  if (self->publisher_ == nullptr || self->subscriber_ == nullptr) {
    *error = "could not create the DDS publisher/subscriber";
    return nullptr;
  }
  return self;
}

void DdsParticipant::count_written(const std::string& topic, std::size_t bytes) {
  std::lock_guard lock(traffic_mutex_);
  TopicTraffic& t = written_[topic];
  if (t.name.empty()) t.name = topic;
  ++t.messages;
  t.bytes += bytes;
}

std::vector<TopicTraffic> DdsParticipant::written() const {
  std::lock_guard lock(traffic_mutex_);
  std::vector<TopicTraffic> out;
  for (const auto& [name, t] : written_) out.push_back(t);
  return out;
}

DdsParticipant::~DdsParticipant() {
  if (participant_ != nullptr) {
    participant_->set_listener(nullptr);
    participant_->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
}

ErasedTypeSupport* DdsParticipant::type_support(const std::string& dds_type) {
  std::lock_guard lock(mutex_);
  auto it = types_.find(dds_type);
  return it == types_.end() ? nullptr : it->second;
}

dds::Topic* DdsParticipant::topic(const std::string& dds_topic, const std::string& dds_type,
                                  const TypeOps* ops, std::string* error) {
  std::lock_guard lock(mutex_);
  auto type_it = types_.find(dds_type);
  if (type_it == types_.end()) {
    const std::size_t bound = ops != nullptr ? data_sharing_bound(ops->ros_type) : 0;
    auto* support = new ErasedTypeSupport(dds_type, ops, bound);
    dds::TypeSupport type(support);
    if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
      *error = "could not register type " + dds_type;
      return nullptr;
    }
    type_it = types_.emplace(dds_type, support).first;
  } else if (ops != nullptr && type_it->second->ops() == nullptr) {
    type_it->second->set_ops(ops);
  }
  auto topic_it = topics_.find(dds_topic);
  if (topic_it != topics_.end()) {
    if (topic_it->second->get_type_name() != dds_type) {
      *error = "topic " + dds_topic + " already has type " + topic_it->second->get_type_name() +
               ", not " + dds_type;
      return nullptr;
    }
    return topic_it->second;
  }
  dds::Topic* topic = participant_->create_topic(dds_topic, dds_type, dds::TOPIC_QOS_DEFAULT);
  if (topic == nullptr) {
    *error = "could not create topic " + dds_topic;
    return nullptr;
  }
  topics_.emplace(dds_topic, topic);
  return topic;
}

dds::DataWriterQos DdsParticipant::writer_qos(const QoS& qos, bool data_sharing) const {
  dds::DataWriterQos w = publisher_->get_default_datawriter_qos();
  w.reliability().kind = qos.reliability == Reliability::kReliable
                             ? dds::RELIABLE_RELIABILITY_QOS
                             : dds::BEST_EFFORT_RELIABILITY_QOS;
  w.durability().kind = qos.durability == Durability::kVolatile
                            ? dds::VOLATILE_DURABILITY_QOS
                            : dds::TRANSIENT_LOCAL_DURABILITY_QOS;
  if (qos.history == History::kKeepLast) {
    w.history().kind = dds::KEEP_LAST_HISTORY_QOS;
    w.history().depth = static_cast<std::int32_t>(std::max<std::size_t>(1, qos.depth));
  } else {
    w.history().kind = dds::KEEP_ALL_HISTORY_QOS;
  }
  w.endpoint().history_memory_policy = rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  w.publish_mode().kind = dds::SYNCHRONOUS_PUBLISH_MODE;
  w.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 100'000'000);
  if (data_sharing) {
    w.data_sharing().automatic();
  } else {
    w.data_sharing().off();
  }
  return w;
}

dds::DataReaderQos DdsParticipant::reader_qos(const QoS& qos, bool data_sharing) const {
  dds::DataReaderQos r = subscriber_->get_default_datareader_qos();
  r.reliability().kind = qos.reliability == Reliability::kReliable
                             ? dds::RELIABLE_RELIABILITY_QOS
                             : dds::BEST_EFFORT_RELIABILITY_QOS;
  r.durability().kind = qos.durability == Durability::kVolatile
                            ? dds::VOLATILE_DURABILITY_QOS
                            : dds::TRANSIENT_LOCAL_DURABILITY_QOS;
  if (qos.history == History::kKeepLast) {
    r.history().kind = dds::KEEP_LAST_HISTORY_QOS;
    r.history().depth = static_cast<std::int32_t>(std::max<std::size_t>(1, qos.depth));
  } else {
    r.history().kind = dds::KEEP_ALL_HISTORY_QOS;
  }
  r.endpoint().history_memory_policy = rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  if (data_sharing) {
    r.data_sharing().automatic();
  } else {
    r.data_sharing().off();
  }
  return r;
}

bool DdsParticipant::is_local(const rtps::GUID_t& guid) const {
  return guid.guidPrefix == participant_->guid().guidPrefix;
}

void DdsParticipant::on_participant_discovery(dds::DomainParticipant*,
                                              rtps::ParticipantDiscoveryInfo&& info) {
  if (info.status == rtps::ParticipantDiscoveryInfo::REMOVED_PARTICIPANT ||
      info.status == rtps::ParticipantDiscoveryInfo::DROPPED_PARTICIPANT) {
    std::array<std::uint8_t, 12> prefix{};
    std::memcpy(prefix.data(), info.info.m_guid.guidPrefix.value, 12);
    graph_.remove_participant(prefix);
  }
}

void DdsParticipant::on_subscriber_discovery(dds::DomainParticipant*,
                                             rtps::ReaderDiscoveryInfo&& info) {
  EndpointInfo e;
  e.topic = info.info.topicName().to_string();
  e.type = info.info.typeName().to_string();
  e.is_writer = false;
  e.local = is_local(info.info.guid());
  e.qos = qos_from_dds(info.info.m_qos.m_reliability, info.info.m_qos.m_durability);
  e.guid = guid_bytes(info.info.guid());
  const bool removed = info.status == rtps::ReaderDiscoveryInfo::REMOVED_READER;
  graph_.update(e, removed);
}

void DdsParticipant::on_publisher_discovery(dds::DomainParticipant*,
                                            rtps::WriterDiscoveryInfo&& info) {
  EndpointInfo e;
  e.topic = info.info.topicName().to_string();
  e.type = info.info.typeName().to_string();
  e.is_writer = true;
  e.local = is_local(info.info.guid());
  e.qos = qos_from_dds(info.info.m_qos.m_reliability, info.info.m_qos.m_durability);
  e.guid = guid_bytes(info.info.guid());
  const bool removed = info.status == rtps::WriterDiscoveryInfo::REMOVED_WRITER;
  graph_.update(e, removed);
}

}  // namespace vantage::detail
