#pragma once
// Type-erased operations on one message type: what transports and tools need to create,
// serialize and deserialize it without including Fast DDS. Every generated message header
// (<pkg>/msg/<name>.hpp) specialises MessageTraits for its type.
//
// Serialized form (the ROS 2 wire format): a 4-byte encapsulation header (00 01 00 00 = CDR
// little endian) followed by plain XCDR1.

#include <concepts>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace vantage {

struct TypeOps {
  std::string_view ros_type;  ///< "sensor_msgs/msg/LaserScan"
  std::string_view dds_type;  ///< "sensor_msgs::msg::dds_::LaserScan_"
  void* (*create)() = nullptr;
  void (*destroy)(void* message) = nullptr;
  /// Exact serialized size of a message, encapsulation header included.
  std::size_t (*serialized_size)(const void* message) = nullptr;
  /// Serializes into `buffer` (capacity bytes); false when it does not fit.
  bool (*serialize)(const void* message, std::uint8_t* buffer, std::size_t capacity,
                    std::size_t* length) = nullptr;
  /// Deserializes a sample received from anyone: false (never a throw or a crash) when the
  /// sample is malformed (bad encapsulation, truncated, lengths beyond the payload).
  bool (*deserialize)(const std::uint8_t* data, std::size_t length, void* message) = nullptr;
  /// Upper bound of the serialized size as fastddsgen computes it (100 elements per unbounded
  /// sequence); exact for bounded types.
  std::size_t max_serialized_size = 0;
};

template <typename T>
struct MessageTraits;  // specialised by the generated headers

template <typename S>
struct ServiceTraits;  // specialised by the generated service headers

template <typename T>
concept Message = requires {
  { MessageTraits<T>::kRosType } -> std::convertible_to<std::string_view>;
  { MessageTraits<T>::ops() } -> std::same_as<const TypeOps&>;
};

template <typename S>
concept Service = Message<typename S::Request> && Message<typename S::Response> &&
                  requires { ServiceTraits<S>::kRosType; };

template <Message T>
const TypeOps& type_ops() {
  return MessageTraits<T>::ops();
}

}  // namespace vantage
