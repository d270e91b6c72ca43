#include "vloc/features/onnx_test_model.h"

#include <cstdint>
#include <cstring>
#include <random>

namespace vloc::testing {
namespace {

// Protobuf wire format: key = field << 3 | wire type (0 varint, 2 length-delimited, 5 fixed32).
class Proto {
 public:
  Proto& Varint(int field, uint64_t value) {
    Key(field, 0);
    Raw(value);
    return *this;
  }
  Proto& Bytes(int field, const std::string& bytes) {
    Key(field, 2);
    Raw(bytes.size());
    out_ += bytes;
    return *this;
  }
  Proto& Message(int field, const Proto& message) { return Bytes(field, message.out_); }
  Proto& PackedFloats(int field, const std::vector<float>& values) {
    std::string bytes(values.size() * 4, '\0');
    std::memcpy(bytes.data(), values.data(), bytes.size());  // little-endian hosts
    return Bytes(field, bytes);
  }
  const std::string& str() const { return out_; }

 private:
  void Key(int field, int wire) { Raw(static_cast<uint64_t>(field) << 3 | wire); }
  void Raw(uint64_t v) {
    while (v >= 0x80) {
      out_.push_back(static_cast<char>((v & 0x7F) | 0x80));
      v >>= 7;
    }
    out_.push_back(static_cast<char>(v));
  }
  std::string out_;
};

// onnx.proto field numbers used below.
constexpr int kFloat = 1;  // TensorProto.DataType.FLOAT

Proto Dim(uint64_t value) { return Proto().Varint(1, value); }
Proto DimParam(const std::string& name) { return Proto().Bytes(2, name); }

Proto TensorValueInfo(const std::string& name, const std::vector<Proto>& dims) {
  Proto shape;
  for (const Proto& d : dims) shape.Message(1, d);
  Proto tensor_type;
  tensor_type.Varint(1, kFloat).Message(2, shape);
  Proto type;
  type.Message(1, tensor_type);
  return Proto().Bytes(1, name).Message(2, type);
}

Proto Initializer(const std::string& name, const std::vector<int64_t>& dims,
                  const std::vector<float>& values) {
  Proto t;
  for (const int64_t d : dims) t.Varint(1, static_cast<uint64_t>(d));
  t.Varint(2, kFloat).Bytes(8, name).PackedFloats(4, values);
  return t;
}

Proto IntsAttribute(const std::string& name, const std::vector<int64_t>& values) {
  Proto a;
  a.Bytes(1, name);
  for (const int64_t v : values) a.Varint(8, static_cast<uint64_t>(v));
  return a.Varint(20, 7);  // AttributeType INTS
}

}  // namespace

std::vector<float> TinyD2NetWeights(int dim, int stride, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> uniform(-1.0F, 1.0F);
  std::vector<float> w(static_cast<size_t>(dim) * 3 * stride * stride + dim);
  for (float& v : w) v = uniform(rng);
  return w;
}

std::string TinyD2NetModelBytes(int dim, int stride, unsigned seed) {
  const std::vector<float> all = TinyD2NetWeights(dim, stride, seed);
  const size_t num_w = static_cast<size_t>(dim) * 3 * stride * stride;
  const std::vector<float> weights(all.begin(), all.begin() + num_w);
  const std::vector<float> bias(all.begin() + num_w, all.end());

  Proto conv;
  conv.Bytes(1, "input").Bytes(1, "W").Bytes(1, "B").Bytes(2, "conv").Bytes(3, "conv0")
      .Bytes(4, "Conv")
      .Message(5, IntsAttribute("kernel_shape", {stride, stride}))
      .Message(5, IntsAttribute("strides", {stride, stride}));
  Proto relu;
  relu.Bytes(1, "conv").Bytes(2, "dense_features").Bytes(3, "relu0").Bytes(4, "Relu");

  Proto graph;
  graph.Message(1, conv).Message(1, relu).Bytes(2, "tiny_d2net")
      .Message(5, Initializer("W", {dim, 3, stride, stride}, weights))
      .Message(5, Initializer("B", {dim}, bias))
      .Message(11, TensorValueInfo("input", {Dim(1), Dim(3), DimParam("H"), DimParam("W")}))
      .Message(12, TensorValueInfo("dense_features",
                                   {Dim(1), Dim(static_cast<uint64_t>(dim)), DimParam("h"),
                                    DimParam("w")}));
  Proto opset;
  opset.Bytes(1, "").Varint(2, 11);
  Proto model;
  model.Varint(1, 7).Bytes(2, "vloc-test").Message(7, graph).Message(8, opset);
  return model.str();
}

}  // namespace vloc::testing
