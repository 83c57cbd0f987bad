#include "tiny_onnx.hpp"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

namespace vantage::perception::testing {
namespace {

// Protocol-buffer wire format, just enough for onnx.proto's ModelProto.
class Message {
 public:
  Message& integer(int field, std::int64_t v) {
    tag(field, 0);
    varint(static_cast<std::uint64_t>(v));
    return *this;
  }
  Message& bytes(int field, const std::string& v) {
    tag(field, 2);
    varint(v.size());
    data_ += v;
    return *this;
  }
  Message& message(int field, const Message& m) { return bytes(field, m.data_); }
  const std::string& data() const { return data_; }

 private:
  void varint(std::uint64_t v) {
    while (v >= 0x80) {
      data_.push_back(static_cast<char>((v & 0x7f) | 0x80));
      v >>= 7;
    }
    data_.push_back(static_cast<char>(v));
  }
  void tag(int field, int wire) { varint((static_cast<std::uint64_t>(field) << 3) | wire); }
  std::string data_;
};

template <typename T>
std::string raw(const std::vector<T>& values) {
  std::string out(values.size() * sizeof(T), '\0');
  std::memcpy(out.data(), values.data(), out.size());
  return out;
}

// TensorProto: dims = 1, data_type = 2 (FLOAT 1, INT64 7), name = 8, raw_data = 9.
Message float_tensor(const std::string& name, const std::vector<std::int64_t>& dims,
                     const std::vector<float>& values) {
  Message t;
  for (const auto d : dims) t.integer(1, d);
  t.integer(2, 1).bytes(8, name).bytes(9, raw(values));
  return t;
}

Message int64_tensor(const std::string& name, const std::vector<std::int64_t>& dims,
                     const std::vector<std::int64_t>& values) {
  Message t;
  for (const auto d : dims) t.integer(1, d);
  t.integer(2, 7).bytes(8, name).bytes(9, raw(values));
  return t;
}

// ValueInfoProto {name = 1, type = 2 {tensor_type = 1 {elem_type = 1, shape = 2 {dim = 1
// {dim_value = 1}}}}}.
Message value_info(const std::string& name, const std::vector<std::int64_t>& dims) {
  Message shape;
  for (const auto d : dims) shape.message(1, Message().integer(1, d));
  Message tensor;
  tensor.integer(1, 1).message(2, shape);
  Message type;
  type.message(1, tensor);
  Message v;
  v.bytes(1, name).message(2, type);
  return v;
}

// AttributeProto {name = 1, ints = 8, type = 20 (INTS = 7)}.
Message ints_attribute(const std::string& name, const std::vector<std::int64_t>& values) {
  Message a;
  a.bytes(1, name);
  for (const auto v : values) a.integer(8, v);
  a.integer(20, 7);
  return a;
}

// NodeProto {input = 1, output = 2, name = 3, op_type = 4, attribute = 5}.
Message node(const std::vector<std::string>& inputs, const std::string& output,
             const std::string& op, const std::vector<Message>& attributes = {}) {
  Message n;
  for (const auto& i : inputs) n.bytes(1, i);
  n.bytes(2, output).bytes(3, output + "_node").bytes(4, op);
  for (const auto& a : attributes) n.message(5, a);
  return n;
}

}  // namespace

void write_tiny_yolo_onnx(const std::filesystem::path& path, int size, int cell) {
  const int grid = size / cell;
  const int cells = grid * grid;
  constexpr int kRow = 7;  // cx cy w h objectness red green
  std::vector<float> weights(kRow * 3, 0.0f);
  std::vector<float> bias(kRow, 0.0f);
  weights[4 * 3 + 0] = 1.0f;  // objectness = red
  weights[5 * 3 + 0] = 1.0f;  // class 0 = red
  weights[6 * 3 + 1] = 1.0f;  // class 1 = green
  bias[2] = static_cast<float>(cell);
  bias[3] = static_cast<float>(cell);
  std::vector<float> centres(static_cast<std::size_t>(kRow * cells), 0.0f);
  for (int y = 0; y < grid; ++y) {
    for (int x = 0; x < grid; ++x) {
      centres[static_cast<std::size_t>(y * grid + x)] = static_cast<float>(cell * (x + 0.5));
      centres[static_cast<std::size_t>(cells + y * grid + x)] =
          static_cast<float>(cell * (y + 0.5));
    }
  }

  // GraphProto {node = 1, name = 2, initializer = 5, input = 11, output = 12}.
  Message graph;
  graph.message(1, node({"images"}, "pooled", "MaxPool",
                        {ints_attribute("kernel_shape", {cell, cell}),
                         ints_attribute("strides", {cell, cell})}));
  graph.message(1, node({"pooled", "conv_w", "conv_b"}, "conv", "Conv",
                        {ints_attribute("kernel_shape", {1, 1})}));
  graph.message(1, node({"conv", "centres"}, "boxes", "Add"));
  graph.message(1, node({"boxes", "shape"}, "rows", "Reshape"));
  graph.message(1, node({"rows"}, "output", "Transpose", {ints_attribute("perm", {0, 2, 1})}));
  graph.bytes(2, "tiny_yolo");
  graph.message(5, float_tensor("conv_w", {kRow, 3, 1, 1}, weights));
  graph.message(5, float_tensor("conv_b", {kRow}, bias));
  graph.message(5, float_tensor("centres", {1, kRow, grid, grid}, centres));
  graph.message(5, int64_tensor("shape", {3}, {1, kRow, cells}));
  graph.message(11, value_info("images", {1, 3, size, size}));
  graph.message(12, value_info("output", {1, cells, kRow}));

  // ModelProto {ir_version = 1, producer_name = 2, graph = 7, opset_import = 8 {domain = 1,
  // version = 2}}.
  Message opset;
  opset.bytes(1, "").integer(2, 11);
  Message model;
  model.integer(1, 7).bytes(2, "vantage-test").message(7, graph).message(8, opset);
  std::ofstream(path, std::ios::binary) << model.data();
}

}  // namespace vantage::perception::testing
