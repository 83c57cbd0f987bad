#pragma once
// TypeOps for a fastddsgen-generated type (serialize/deserialize/getCdrSerializedSize).
// Included only by the generated type-support sources.

#include <cstring>
#include <new>
#include <stdexcept>

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastcdr/exceptions/Exception.h>

#include <vantage/serialization/cdr_codec.hpp>
#include <vantage/serialization/type_ops.hpp>

namespace vantage {

namespace detail {

inline constexpr std::size_t kEncapsulationSize = 4;

template <typename T>
std::size_t cdr_serialized_size(const void* message) {
  return kEncapsulationSize + T::getCdrSerializedSize(*static_cast<const T*>(message));
}

template <typename T>
bool cdr_serialize(const void* message, std::uint8_t* buffer, std::size_t capacity,
                   std::size_t* length) {
  eprosima::fastcdr::FastBuffer fast_buffer(reinterpret_cast<char*>(buffer), capacity);
  eprosima::fastcdr::Cdr cdr(fast_buffer, eprosima::fastcdr::Cdr::LITTLE_ENDIANNESS,
                             eprosima::fastcdr::Cdr::DDS_CDR);
  try {
    cdr.serialize_encapsulation();
    static_cast<const T*>(message)->serialize(cdr);
  } catch (const eprosima::fastcdr::exception::Exception&) {
    return false;
  }
  *length = cdr.getSerializedDataLength();
  return true;
}

template <typename T>
bool cdr_deserialize(const std::uint8_t* data, std::size_t length, void* message) {
  // Every length is checked against the payload first, so that a hostile sequence length can
  // neither throw out of the generated code nor make it allocate gigabytes.
  static const idl::StructDef* const schema =
      idl::find_struct(MessageTraits<T>::kDdsType).value_or(nullptr);
  if (schema == nullptr || !idl::validate(*schema, data, length)) return false;
  eprosima::fastcdr::FastBuffer fast_buffer(
      reinterpret_cast<char*>(const_cast<std::uint8_t*>(data)), length);
  eprosima::fastcdr::Cdr cdr(fast_buffer, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN,
                             eprosima::fastcdr::Cdr::DDS_CDR);
  try {
    cdr.read_encapsulation();
    static_cast<T*>(message)->deserialize(cdr);
  } catch (const eprosima::fastcdr::exception::Exception&) {
    return false;
  } catch (const std::bad_alloc&) {
    return false;
  } catch (const std::length_error&) {
    return false;
  }
  return true;
}

}  // namespace detail

template <typename T>
TypeOps make_cdr_type_ops(std::string_view ros_type, std::string_view dds_type) {
  TypeOps ops;
  ops.ros_type = ros_type;
  ops.dds_type = dds_type;
  ops.create = []() -> void* { return new T(); };
  ops.destroy = [](void* message) { delete static_cast<T*>(message); };
  ops.serialized_size = &detail::cdr_serialized_size<T>;
  ops.serialize = &detail::cdr_serialize<T>;
  ops.deserialize = &detail::cdr_deserialize<T>;
  ops.max_serialized_size = detail::kEncapsulationSize + T::getMaxCdrSerializedSize();
  return ops;
}

}  // namespace vantage
