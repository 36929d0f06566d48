#include "offline/onnx/onnx_proto.h"

#include <limits>
#include <stdexcept>

#include "offline/onnx/onnx_wire.h"

namespace acas::offline {
namespace {

// Field numbers of onnx/onnx.proto.
namespace model_field {
constexpr std::uint32_t kIrVersion = 1, kProducerName = 2, kProducerVersion = 3, kGraph = 7,
                        kOpsetImport = 8;
}
namespace opset_field {
constexpr std::uint32_t kDomain = 1, kVersion = 2;
}
namespace graph_field {
constexpr std::uint32_t kNode = 1, kName = 2, kInitializer = 5, kInput = 11, kOutput = 12;
}
namespace node_field {
constexpr std::uint32_t kInput = 1, kOutput = 2, kName = 3, kOpType = 4, kAttribute = 5,
                        kDomain = 7;
}
namespace attribute_field {
constexpr std::uint32_t kName = 1, kF = 2, kI = 3, kT = 5, kType = 20;
}
namespace tensor_field {
constexpr std::uint32_t kDims = 1, kDataType = 2, kFloatData = 4, kName = 8, kRawData = 9,
                        kDataLocation = 14;
}
namespace value_info_field {
constexpr std::uint32_t kName = 1, kType = 2;
}
constexpr std::uint32_t kTypeTensorType = 1;  // TypeProto.tensor_type
namespace tensor_type_field {
constexpr std::uint32_t kElemType = 1, kShape = 2;
}
constexpr std::uint32_t kShapeDim = 1;  // TensorShapeProto.dim
namespace dimension_field {
constexpr std::uint32_t kDimValue = 1, kDimParam = 2;
}
constexpr std::int64_t kDataLocationExternal = 1;

std::int32_t int32(const WireReader& r, const WireField& f) {
  return static_cast<std::int32_t>(r.int64(f));
}

OnnxTensor decode_tensor(WireReader r) {
  OnnxTensor t;
  WireField f;
  while (r.next(f)) {
    switch (f.number) {
      case tensor_field::kDims:
        r.append_int64s(f, t.dims);
        break;
      case tensor_field::kDataType:
        t.data_type = int32(r, f);
        break;
      case tensor_field::kFloatData:
        r.append_floats(f, t.float_data);
        break;
      case tensor_field::kName:
        t.name = r.text(f);
        break;
      case tensor_field::kRawData:
        r.text(f);  // checks the wire type
        t.raw_data.assign(f.data.begin(), f.data.end());
        break;
      case tensor_field::kDataLocation:
        t.external = r.int64(f) == kDataLocationExternal;
        break;
      default:
        break;
    }
  }
  return t;
}

OnnxAttribute decode_attribute(WireReader r) {
  OnnxAttribute a;
  WireField f;
  while (r.next(f)) {
    switch (f.number) {
      case attribute_field::kName:
        a.name = r.text(f);
        break;
      case attribute_field::kF:
        a.f = r.float32(f);
        break;
      case attribute_field::kI:
        a.i = r.int64(f);
        break;
      case attribute_field::kT:
        a.t = decode_tensor(r.nested(f));
        break;
      case attribute_field::kType:
        a.type = int32(r, f);
        break;
      default:
        break;
    }
  }
  return a;
}

OnnxNode decode_node(WireReader r) {
  OnnxNode n;
  WireField f;
  while (r.next(f)) {
    switch (f.number) {
      case node_field::kInput:
        n.inputs.push_back(r.text(f));
        break;
      case node_field::kOutput:
        n.outputs.push_back(r.text(f));
        break;
      case node_field::kName:
        n.name = r.text(f);
        break;
      case node_field::kOpType:
        n.op_type = r.text(f);
        break;
      case node_field::kAttribute:
        n.attributes.push_back(decode_attribute(r.nested(f)));
        break;
      case node_field::kDomain:
        n.domain = r.text(f);
        break;
      default:
        break;
    }
  }
  return n;
}

void decode_shape(WireReader r, OnnxValueInfo& v) {
  WireField f;
  while (r.next(f)) {
    if (f.number != kShapeDim) {
      continue;
    }
    WireReader dim = r.nested(f);
    std::int64_t size = -1;
    std::string param;
    WireField d;
    while (dim.next(d)) {
      if (d.number == dimension_field::kDimValue) {
        size = dim.int64(d);
      } else if (d.number == dimension_field::kDimParam) {
        param = dim.text(d);
      }
    }
    v.dims.push_back(size);
    v.dim_params.push_back(param);
  }
}

OnnxValueInfo decode_value_info(WireReader r) {
  OnnxValueInfo v;
  WireField f;
  while (r.next(f)) {
    if (f.number == value_info_field::kName) {
      v.name = r.text(f);
    } else if (f.number == value_info_field::kType) {
      WireReader type = r.nested(f);
      WireField t;
      while (type.next(t)) {
        if (t.number != kTypeTensorType) {
          continue;
        }
        WireReader tensor = type.nested(t);
        WireField e;
        while (tensor.next(e)) {
          if (e.number == tensor_type_field::kElemType) {
            v.elem_type = int32(tensor, e);
          } else if (e.number == tensor_type_field::kShape) {
            decode_shape(tensor.nested(e), v);
          }
        }
      }
    }
  }
  return v;
}

OnnxGraph decode_graph(WireReader r) {
  OnnxGraph g;
  WireField f;
  while (r.next(f)) {
    switch (f.number) {
      case graph_field::kNode:
        g.nodes.push_back(decode_node(r.nested(f)));
        break;
      case graph_field::kName:
        g.name = r.text(f);
        break;
      case graph_field::kInitializer:
        g.initializers.push_back(decode_tensor(r.nested(f)));
        break;
      case graph_field::kInput:
        g.inputs.push_back(decode_value_info(r.nested(f)));
        break;
      case graph_field::kOutput:
        g.outputs.push_back(decode_value_info(r.nested(f)));
        break;
      default:
        break;
    }
  }
  return g;
}

WireWriter encode_tensor(const OnnxTensor& t) {
  WireWriter w;
  for (const std::int64_t d : t.dims) {
    w.int64(tensor_field::kDims, d);
  }
  w.int64(tensor_field::kDataType, t.data_type);
  w.text(tensor_field::kName, t.name);
  std::vector<std::uint8_t> raw;
  append_le_floats(raw, t.float_data);
  w.bytes(tensor_field::kRawData, raw);
  return w;
}

WireWriter encode_node(const OnnxNode& n) {
  WireWriter w;
  for (const std::string& in : n.inputs) {
    w.text(node_field::kInput, in);
  }
  for (const std::string& out : n.outputs) {
    w.text(node_field::kOutput, out);
  }
  w.text(node_field::kName, n.name);
  w.text(node_field::kOpType, n.op_type);
  for (const OnnxAttribute& a : n.attributes) {
    WireWriter attr;
    attr.text(attribute_field::kName, a.name);
    if (a.t) {
      attr.message(attribute_field::kT, encode_tensor(*a.t));
    } else if (a.type == kOnnxAttributeFloat) {
      attr.float32(attribute_field::kF, a.f);
    } else {
      attr.int64(attribute_field::kI, a.i);
    }
    attr.int64(attribute_field::kType, a.type);
    w.message(node_field::kAttribute, attr);
  }
  return w;
}

WireWriter encode_value_info(const OnnxValueInfo& v) {
  WireWriter shape;
  for (std::size_t i = 0; i < v.dims.size(); ++i) {
    WireWriter dim;
    if (v.dim_params[i].empty()) {
      dim.int64(dimension_field::kDimValue, v.dims[i]);
    } else {
      dim.text(dimension_field::kDimParam, v.dim_params[i]);
    }
    shape.message(kShapeDim, dim);
  }
  WireWriter tensor;
  tensor.int64(tensor_type_field::kElemType, v.elem_type);
  tensor.message(tensor_type_field::kShape, shape);
  WireWriter type;
  type.message(kTypeTensorType, tensor);
  WireWriter w;
  w.text(value_info_field::kName, v.name);
  w.message(value_info_field::kType, type);
  return w;
}

}  // namespace

const OnnxAttribute* OnnxNode::attribute(const std::string& attribute_name) const {
  for (const OnnxAttribute& a : attributes) {
    if (a.name == attribute_name) {
      return &a;
    }
  }
  return nullptr;
}

OnnxModelProto decode_onnx_model(std::span<const std::uint8_t> bytes, const std::string& source) {
  WireReader r(bytes, source);
  OnnxModelProto m;
  bool has_graph = false;
  WireField f;
  while (r.next(f)) {
    switch (f.number) {
      case model_field::kIrVersion:
        m.ir_version = r.int64(f);
        break;
      case model_field::kProducerName:
        m.producer_name = r.text(f);
        break;
      case model_field::kProducerVersion:
        m.producer_version = r.text(f);
        break;
      case model_field::kGraph:
        m.graph = decode_graph(r.nested(f));
        has_graph = true;
        break;
      case model_field::kOpsetImport: {
        WireReader o = r.nested(f);
        OnnxOpset opset;
        WireField of;
        while (o.next(of)) {
          if (of.number == opset_field::kDomain) {
            opset.domain = o.text(of);
          } else if (of.number == opset_field::kVersion) {
            opset.version = o.int64(of);
          }
        }
        m.opsets.push_back(opset);
        break;
      }
      default:
        break;
    }
  }
  if (!has_graph || m.ir_version <= 0) {
    r.fail(0, std::string("no ") + (has_graph ? "ir_version" : "graph") +
                  " field: these bytes are not an ONNX model (ModelProto); check the file");
  }
  return m;
}

std::vector<std::uint8_t> encode_onnx_model(const OnnxModelProto& m) {
  WireWriter graph;
  for (const OnnxNode& n : m.graph.nodes) {
    graph.message(graph_field::kNode, encode_node(n));
  }
  graph.text(graph_field::kName, m.graph.name);
  for (const OnnxTensor& t : m.graph.initializers) {
    graph.message(graph_field::kInitializer, encode_tensor(t));
  }
  for (const OnnxValueInfo& v : m.graph.inputs) {
    graph.message(graph_field::kInput, encode_value_info(v));
  }
  for (const OnnxValueInfo& v : m.graph.outputs) {
    graph.message(graph_field::kOutput, encode_value_info(v));
  }
  WireWriter w;
  w.int64(model_field::kIrVersion, m.ir_version);
  w.text(model_field::kProducerName, m.producer_name);
  w.text(model_field::kProducerVersion, m.producer_version);
  w.message(model_field::kGraph, graph);
  for (const OnnxOpset& o : m.opsets) {
    WireWriter opset;
    opset.text(opset_field::kDomain, o.domain);
    opset.int64(opset_field::kVersion, o.version);
    w.message(model_field::kOpsetImport, opset);
  }
  return w.data();
}

std::vector<float> onnx_float_values(const OnnxTensor& t, const std::string& user) {
  const std::string what = user + ": tensor '" + t.name + "'";
  if (t.external) {
    throw std::runtime_error(what +
                             " is stored in an external file; save the model with its weights "
                             "inside (onnx.save(..., save_as_external_data=False))");
  }
  if (t.data_type != kOnnxFloat) {
    throw std::runtime_error(what + " has data type " + std::to_string(t.data_type) +
                             ", expected float32 (1); convert the model's weights to float32");
  }
  std::int64_t count = 1;
  for (const std::int64_t d : t.dims) {
    if (d < 0 || (d > 0 && count > std::numeric_limits<std::int32_t>::max() / d)) {
      throw std::runtime_error(what + " has a negative or absurd dimension " + std::to_string(d));
    }
    count *= d;
  }
  std::vector<float> values = t.float_data;
  if (!t.raw_data.empty()) {
    if (!values.empty() || t.raw_data.size() % 4 != 0) {
      throw std::runtime_error(what + " holds both raw_data and float_data, or raw_data of " +
                               std::to_string(t.raw_data.size()) +
                               " bytes (not a multiple of 4); the file is corrupt");
    }
    values = le_floats(t.raw_data);
  }
  if (static_cast<std::int64_t>(values.size()) != count) {
    throw std::runtime_error(what + " holds " + std::to_string(values.size()) +
                             " values, its dims say " + std::to_string(count) +
                             "; the file is corrupt or truncated");
  }
  return values;
}

}  // namespace acas::offline
