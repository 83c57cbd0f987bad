#pragma once
// Fast DDS behind the framework: one participant per context with the project's discovery and
// transport settings, one type support per DDS type name, the discovered graph.

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>

#include <vantage/graph.hpp>
#include <vantage/qos.hpp>
#include <vantage/serialization/type_ops.hpp>

namespace vantage::detail {

/// What is handed to DataWriter::write and DataReader::take: a typed message, or the raw
/// serialized bytes (tools that record or echo any type).
struct DdsSample {
  void* message = nullptr;                 ///< an instance of the type (TypeOps::create)
  std::vector<std::uint8_t>* raw = nullptr;  ///< encapsulation header + CDR
};

/// Set by a deserialization that failed in the current thread (DataReader::take does not
/// report it); the reader checks and clears it after each take.
bool take_deserialization_failed();

/// One TopicDataType per DDS type name and participant. Types compiled into the program
/// serialize through their TypeOps; every type can also move raw bytes. Types with a
/// data-sharing bound are declared bounded so that local processes exchange them through
/// shared memory without copies in the transport.
class ErasedTypeSupport : public eprosima::fastdds::dds::TopicDataType {
 public:
  ErasedTypeSupport(std::string dds_type, const TypeOps* ops, std::size_t bound);

  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override;
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override;
  std::function<uint32_t()> getSerializedSizeProvider(void* data) override;
  void* createData() override;
  void deleteData(void* data) override;
  bool getKey(void* data, eprosima::fastrtps::rtps::InstanceHandle_t* handle,
              bool force_md5) override;
  bool is_bounded() const override { return bound_ > 0; }

  const TypeOps* ops() const { return ops_.load(); }
  /// A raw support learns its typed operations when a typed endpoint appears.
  void set_ops(const TypeOps* ops) { ops_.store(ops); }
  std::size_t bound() const { return bound_; }

 private:
  std::atomic<const TypeOps*> ops_;
  std::size_t bound_;
};

/// An endpoint seen through discovery (another participant's, or this one's).
struct EndpointInfo {
  std::string topic;    ///< DDS topic name (rt/scan)
  std::string type;     ///< DDS type name
  bool is_writer = false;
  bool local = false;   ///< belongs to this participant
  QoS qos;
  std::array<std::uint8_t, 16> guid{};
};

class GraphCache {
 public:
  void update(const EndpointInfo& info, bool removed);
  void remove_participant(const std::array<std::uint8_t, 12>& prefix);
  std::vector<EndpointInfo> endpoints() const;
  std::size_t remote_count(const std::string& topic, bool writers) const;
  std::uint64_t version() const { return version_.load(); }

 private:
  mutable std::mutex mutex_;
  std::map<std::array<std::uint8_t, 16>, EndpointInfo> endpoints_;
  std::atomic<std::uint64_t> version_{0};
};

class DdsParticipant : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
  /// Creates the participant; on failure returns nullptr and says why in `error`.
  /// `shared_memory`: also offer the shared-memory transport (peers on the same host).
  static std::unique_ptr<DdsParticipant> create(int domain_id, bool localhost_only,
                                                bool shared_memory, double lease_s,
                                                const std::string& name, std::string* error);
  ~DdsParticipant() override;

  eprosima::fastdds::dds::DomainParticipant* participant() { return participant_; }
  eprosima::fastdds::dds::Publisher* publisher() { return publisher_; }
  eprosima::fastdds::dds::Subscriber* subscriber() { return subscriber_; }
  GraphCache& graph() { return graph_; }

  /// The topic, creating it and registering its type support on first use. `ops` may be null
  /// (raw endpoints). Fails when the topic exists with another type.
  eprosima::fastdds::dds::Topic* topic(const std::string& dds_topic, const std::string& dds_type,
                                       const TypeOps* ops, std::string* error);
  ErasedTypeSupport* type_support(const std::string& dds_type);

  eprosima::fastdds::dds::DataWriterQos writer_qos(const QoS& qos, bool data_sharing) const;
  eprosima::fastdds::dds::DataReaderQos reader_qos(const QoS& qos, bool data_sharing) const;

  bool is_local(const eprosima::fastrtps::rtps::GUID_t& guid) const;
  /// Counts a sample written to DDS on `topic` (ROS name; serialized bytes, once per sample).
  void count_written(const std::string& topic, std::size_t bytes);
  std::vector<TopicTraffic> written() const;
  /// Keeps local endpoints in the graph (Fast DDS reports only remote ones).
  void add_local_endpoint(const EndpointInfo& info) { graph_.update(info, false); }
  void remove_local_endpoint(const EndpointInfo& info) { graph_.update(info, true); }

  void on_participant_discovery(eprosima::fastdds::dds::DomainParticipant* participant,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override;
  void on_subscriber_discovery(eprosima::fastdds::dds::DomainParticipant* participant,
                               eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& info) override;
  void on_publisher_discovery(eprosima::fastdds::dds::DomainParticipant* participant,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override;

 private:
  DdsParticipant() = default;

  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::mutex mutex_;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
  std::map<std::string, ErasedTypeSupport*> types_;
  GraphCache graph_;
  mutable std::mutex traffic_mutex_;
  std::map<std::string, TopicTraffic> written_;
};

/// The data-sharing bound of a ROS type (bytes; 0 = unbounded, no data sharing). Large
/// messages (images, point clouds, maps) get one so that they cross processes at full rate.
std::size_t data_sharing_bound(std::string_view ros_type);

std::array<std::uint8_t, 16> guid_bytes(const eprosima::fastrtps::rtps::GUID_t& guid);
QoS qos_from_dds(const eprosima::fastdds::dds::ReliabilityQosPolicy& reliability,
                 const eprosima::fastdds::dds::DurabilityQosPolicy& durability);

}  // namespace vantage::detail
