#include "offline/onnx/onnx_model.h"

#include <algorithm>
#include <limits>
#include <map>
#include <stdexcept>

#include "offline/common/atomic_file.h"

namespace acas::offline {
namespace {

// One input normalization step, applied to the normalization in graph order.
struct NormStep {
  bool divide = false;
  std::vector<float> values;
  std::string node;
};

// Walks the nodes in graph order (ONNX requires a topological order), following the one value
// that flows from the graph input to the graph output.
class ChainImporter {
 public:
  ChainImporter(const OnnxGraph& graph, const std::string& source) : source_(source) {
    for (const OnnxTensor& t : graph.initializers) {
      constants_[t.name] = t;
    }
    for (const OnnxValueInfo& v : graph.inputs) {
      if (!constants_.contains(v.name)) {  // older exporters also list initializers as inputs
        if (!input_.name.empty()) {
          fail("the graph has inputs '" + input_.name + "' and '" + v.name +
               "'; an MLP has one input");
        }
        input_ = v;
      }
    }
    if (input_.name.empty() || graph.outputs.size() != 1) {
      fail("the graph has " + std::to_string(graph.outputs.size()) + " outputs and " +
           (input_.name.empty() ? "no" : "one") + " non-constant input; an MLP has one of each");
    }
    if (input_.elem_type != kOnnxFloat) {
      fail("graph input '" + input_.name + "' has element type " +
           std::to_string(input_.elem_type) + ", expected float32 (1)");
    }
    current_ = input_.name;
    for (std::size_t i = 0; i < graph.nodes.size(); ++i) {
      node(graph.nodes[i], i);
    }
    if (current_ != graph.outputs.front().name) {
      fail("graph output '" + graph.outputs.front().name +
           "' is not the end of the chain of nodes from the input (which ends at '" + current_ +
           "')");
    }
    if (layers_.empty()) {
      fail("the graph has no Gemm or MatMul layer; it is not an MLP");
    }
    if (!open_) {
      fail("the output passes through a Relu (" + last_relu_ +
           "); the last layer of an MLP here is linear, so remove the final activation");
    }
  }

  FloatMlp model(mlp::OutputRule rule) {
    const Eigen::Index in = layers_.front().weights.cols();
    check_input_width(in);
    InputNormalization norm{Eigen::VectorXf::Constant(in, std::numeric_limits<float>::lowest()),
                            Eigen::VectorXf::Constant(in, std::numeric_limits<float>::max()),
                            Eigen::VectorXf::Zero(in), Eigen::VectorXf::Ones(in)};
    for (const NormStep& step : norm_) {
      const Eigen::VectorXf c = broadcast(step.values, in, step.node);
      if (step.divide) {
        norm.range.array() *= c.array();
      } else {
        norm.mean.array() += c.array() * norm.range.array();
      }
      if (!(norm.range.array() > 0.0F).all() || !norm.range.allFinite() || !norm.mean.allFinite()) {
        fail(step.node +
             " makes an input's scale non-positive or non-finite; the normalization "
             "must divide by positive values");
      }
    }
    const Eigen::Index out = layers_.back().weights.rows();
    OutputAffine affine{Eigen::VectorXf::Ones(out), Eigen::VectorXf::Zero(out)};
    try {
      return FloatMlp(std::move(layers_), std::move(norm), std::move(affine), rule, 0);
    } catch (const std::invalid_argument& e) {
      fail(e.what());
    }
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error(source_ + ": " + what);
  }

  void node(const OnnxNode& n, std::size_t index) {
    const std::string label = "node '" + (n.name.empty() ? "#" + std::to_string(index) : n.name) +
                              "' (" + n.op_type + ")";
    if (!n.domain.empty() && n.domain != "ai.onnx") {
      fail(label + " is from operator domain '" + n.domain +
           "'; only standard ONNX operators are supported");
    }
    if (n.outputs.size() != 1) {
      fail(label + " has " + std::to_string(n.outputs.size()) + " outputs, expected 1");
    }
    if (n.op_type == "Constant") {
      const OnnxAttribute* value = n.attribute("value");
      if (value == nullptr || !value->t) {
        fail(label + " has no tensor 'value'; only tensor constants are supported");
      }
      constants_[n.outputs.front()] = *value->t;
      return;
    }
    if (n.op_type == "Gemm") {
      gemm(n, label);
    } else if (n.op_type == "MatMul") {
      matmul(n, label);
    } else if (n.op_type == "Add") {
      const std::size_t c = constant_operand(n, label);
      if (!open_) {
        fail(label +
             " adds to a value that is not a layer's linear output; Add is supported "
             "as the bias after a MatMul or Gemm only");
      }
      DenseLayer& last = layers_.back();
      last.bias += broadcast(values(n, c, label), last.bias.size(), label);
    } else if (n.op_type == "Sub" || n.op_type == "Div") {
      if (constant_operand(n, label) != 1) {
        fail(label +
             " takes the data as its second operand; input normalization is x - mean "
             "and x / scale");
      }
      if (!layers_.empty()) {
        fail(label +
             " comes after the first layer; Sub and Div are supported as input "
             "normalization only, before the first Gemm or MatMul");
      }
      norm_.push_back({n.op_type == "Div", values(n, 1, label), label});
    } else if (n.op_type == "Relu") {
      data_input(n, label);
      if (!open_) {
        fail(label +
             " does not follow a Gemm or MatMul layer; an MLP applies Relu to a "
             "layer's output");
      }
      open_ = false;
      last_relu_ = label;
    } else if (n.op_type == "Flatten") {
      data_input(n, label);
      const OnnxAttribute* axis = n.attribute("axis");
      if (axis != nullptr && axis->i != 1) {
        fail(label + " has axis " + std::to_string(axis->i) +
             "; only axis 1 (keep the batch, flatten the features) is supported");
      }
    } else if (n.op_type == "Identity") {
      data_input(n, label);
    } else {
      fail(label +
           " is not supported; an MLP here is Gemm or MatMul+Add, Relu, Flatten, Identity and "
           "Sub/Div input normalization");
    }
    current_ = n.outputs.front();
  }

  void gemm(const OnnxNode& n, const std::string& label) {
    auto attribute = [&](const char* name, std::int32_t type, float fallback) {
      const OnnxAttribute* a = n.attribute(name);
      if (a == nullptr) {
        return fallback;
      }
      if (a->type != type) {
        fail(label + " attribute '" + name + "' has type " + std::to_string(a->type) +
             ", expected " + std::to_string(type));
      }
      return type == kOnnxAttributeFloat ? a->f : static_cast<float>(a->i);
    };
    const float alpha = attribute("alpha", kOnnxAttributeFloat, 1.0F);
    const float beta = attribute("beta", kOnnxAttributeFloat, 1.0F);
    if (attribute("transA", kOnnxAttributeInt, 0.0F) != 0.0F) {
      fail(label + " has transA = 1; the data must be its first operand untransposed");
    }
    const bool trans_b = attribute("transB", kOnnxAttributeInt, 0.0F) != 0.0F;
    const std::vector<float> b = matrix(n, 1, label);
    const OnnxTensor& t = constant(n, 1, label);
    // Row-major B read column-major is B^T: with transB, B is outputs x inputs (ours).
    const Eigen::Map<const Eigen::MatrixXf> bt(b.data(), t.dims[1], t.dims[0]);
    Eigen::MatrixXf weights = trans_b ? Eigen::MatrixXf(bt.transpose()) : Eigen::MatrixXf(bt);
    weights *= alpha;
    Eigen::VectorXf bias = Eigen::VectorXf::Zero(weights.rows());
    if (n.inputs.size() > 2 && !n.inputs[2].empty()) {
      bias = beta * broadcast(values(n, 2, label), bias.size(), label);
    }
    add_layer(weights, bias, label);
  }

  // X W (torch.onnx.export, VNN-COMP), or W x on a 1-D input (sisl/NNet's nnet2onnx).
  void matmul(const OnnxNode& n, const std::string& label) {
    const std::size_t w = !n.inputs.empty() && n.inputs[0] == current_ ? 1 : 0;
    if (w == 0 && input_.dims.size() != 1) {
      fail(label +
           " multiplies a constant by the data; that is a layer only on a 1-D graph "
           "input (W x), and '" +
           input_.name + "' has " + std::to_string(input_.dims.size()) + " dimensions");
    }
    const std::vector<float> b = matrix(n, w, label);
    const OnnxTensor& t = constant(n, w, label);
    // Row-major read column-major is the transpose: of X W's inputs x outputs B, ours; of W x's
    // outputs x inputs W, its transpose.
    const Eigen::Map<const Eigen::MatrixXf> read(b.data(), t.dims[1], t.dims[0]);
    const Eigen::MatrixXf weights =
        w == 1 ? Eigen::MatrixXf(read) : Eigen::MatrixXf(read.transpose());
    add_layer(weights, Eigen::VectorXf::Zero(weights.rows()), label);
  }

  void add_layer(const Eigen::MatrixXf& weights, const Eigen::VectorXf& bias,
                 const std::string& label) {
    if (open_) {
      fail(label +
           " follows a linear layer without a Relu between them; an MLP here applies "
           "Relu after every layer but the last");
    }
    if (!layers_.empty() && layers_.back().weights.rows() != weights.cols()) {
      fail(label + " takes " + std::to_string(weights.cols()) + " inputs, the layer before gives " +
           std::to_string(layers_.back().weights.rows()));
    }
    layers_.push_back({weights, bias});
    open_ = true;
  }

  // The node's data operand must be the value the chain has reached.
  void data_input(const OnnxNode& n, const std::string& label, std::size_t index = 0) const {
    if (n.inputs.size() <= index || n.inputs[index] != current_) {
      fail(label + " reads '" + (n.inputs.size() > index ? n.inputs[index] : "") +
           "', not the value the chain has reached ('" + current_ +
           "'); only a single chain of layers is an MLP");
    }
  }

  // For a binary elementwise node: which operand is the constant (the other is the data).
  std::size_t constant_operand(const OnnxNode& n, const std::string& label) const {
    if (n.inputs.size() != 2) {
      fail(label + " has " + std::to_string(n.inputs.size()) + " inputs, expected 2");
    }
    const std::size_t c = n.inputs[0] == current_ ? 1 : 0;
    data_input(n, label, 1 - c);
    return c;
  }

  const OnnxTensor& constant(const OnnxNode& n, std::size_t index, const std::string& label) const {
    const auto it = index < n.inputs.size() ? constants_.find(n.inputs[index]) : constants_.end();
    if (it == constants_.end()) {
      fail(label + " input " + std::to_string(index) + " ('" +
           (index < n.inputs.size() ? n.inputs[index] : "") +
           "') is not an initializer or Constant; an MLP's weights are constants");
    }
    return it->second;
  }

  std::vector<float> values(const OnnxNode& n, std::size_t index, const std::string& label) const {
    return onnx_float_values(constant(n, index, label), source_ + ": " + label);
  }

  // A 2-D weight operand (0 or 1); the other operand must be the chain's value.
  std::vector<float> matrix(const OnnxNode& n, std::size_t index, const std::string& label) const {
    data_input(n, label, 1 - index);
    const OnnxTensor& t = constant(n, index, label);
    if (t.dims.size() != 2 || t.dims[0] < 1 || t.dims[1] < 1) {
      fail(label + " weight '" + t.name + "' has " + std::to_string(t.dims.size()) +
           " dimensions, expected a 2-D matrix");
    }
    return values(n, index, label);
  }

  // A per-feature operand: one value for all, or one per feature.
  Eigen::VectorXf broadcast(const std::vector<float>& values, Eigen::Index size,
                            const std::string& label) const {
    if (values.size() == 1) {
      return Eigen::VectorXf::Constant(size, values.front());
    }
    if (static_cast<Eigen::Index>(values.size()) != size) {
      fail(label + " has a constant of " + std::to_string(values.size()) + " values for " +
           std::to_string(size) + " features; expected 1 or " + std::to_string(size));
    }
    return Eigen::Map<const Eigen::VectorXf>(values.data(), size);
  }

  // The declared input shape, where fixed, must match the first layer (the batch dimension
  // aside).
  void check_input_width(Eigen::Index in) const {
    std::int64_t features = 1;
    for (std::size_t i = input_.dims.size() > 1 ? 1 : 0; i < input_.dims.size(); ++i) {
      if (input_.dims[i] < 0) {
        return;
      }
      features *= input_.dims[i];
    }
    if (!input_.dims.empty() && features != in) {
      fail("graph input '" + input_.name + "' has " + std::to_string(features) +
           " features, the first layer takes " + std::to_string(in));
    }
  }

  const std::string& source_;
  std::map<std::string, OnnxTensor> constants_;
  OnnxValueInfo input_;
  std::string current_;
  std::vector<NormStep> norm_;
  std::vector<DenseLayer> layers_;
  bool open_ = false;  // the last layer's linear output has not been through a Relu yet
  std::string last_relu_;
};

OnnxTensor tensor(std::string name, std::vector<std::int64_t> dims, const float* values) {
  std::size_t count = 1;
  for (const std::int64_t d : dims) {
    count *= static_cast<std::size_t>(d);
  }
  return {std::move(name),
          std::move(dims),
          kOnnxFloat,
          std::vector<float>(values, values + count),
          {},
          false};
}

OnnxValueInfo batch_of(std::string name, Eigen::Index width) {
  return {std::move(name), kOnnxFloat, {-1, width}, {"batch", ""}};
}

OnnxNode node(std::string name, std::string op, std::vector<std::string> inputs,
              std::string output) {
  return {std::move(name), std::move(op), "", std::move(inputs), {std::move(output)}, {}};
}

}  // namespace

FloatMlp import_onnx(const OnnxModelProto& proto, const std::string& source, mlp::OutputRule rule) {
  // Operators mean what their opset says; a model without one is incomplete (and the checker
  // refuses it).
  if (std::none_of(proto.opsets.begin(), proto.opsets.end(),
                   [](const OnnxOpset& o) { return o.domain.empty() || o.domain == "ai.onnx"; })) {
    throw std::runtime_error(source +
                             ": no opset_import for the standard ONNX domain; the model is "
                             "incomplete (truncated?) or not an ONNX model");
  }
  return ChainImporter(proto.graph, source).model(rule);
}

FloatMlp import_onnx(std::span<const std::uint8_t> bytes, const std::string& source,
                     mlp::OutputRule rule) {
  return import_onnx(decode_onnx_model(bytes, source), source, rule);
}

FloatMlp import_onnx(const std::filesystem::path& path, mlp::OutputRule rule) {
  return import_onnx(read_file(path), path.string(), rule);
}

OnnxModelProto onnx_from_mlp(const FloatMlp& model, bool physical_inputs) {
  OnnxModelProto proto;
  proto.ir_version = 7;
  proto.opsets = {{"", 13}};
  proto.producer_name = "acas";
  proto.producer_version = "1";
  OnnxGraph& g = proto.graph;
  g.name = "acas_mlp";
  g.inputs = {batch_of("input", model.input_dim())};
  g.outputs = {batch_of("output", model.output_dim())};
  std::string value = "input";
  if (physical_inputs) {
    const InputNormalization& norm = model.input();
    const std::vector<std::int64_t> dims{model.input_dim()};
    g.initializers.push_back(tensor("input_mean", dims, norm.mean.data()));
    g.initializers.push_back(tensor("input_range", dims, norm.range.data()));
    g.nodes.push_back(node("normalize/Sub", "Sub", {value, "input_mean"}, "centered"));
    g.nodes.push_back(node("normalize/Div", "Div", {"centered", "input_range"}, "normalized"));
    value = "normalized";
  }
  for (std::size_t l = 0; l < model.num_layers(); ++l) {
    const DenseLayer& layer = model.layers()[l];
    const std::string prefix = "layer" + std::to_string(l);
    // Gemm with transB reads B as outputs x inputs, row-major: our column-major weights'
    // transpose, which is what a row-major copy of weights.transpose() holds.
    const Eigen::MatrixXf b = layer.weights.transpose();
    g.initializers.push_back(
        tensor(prefix + ".weight", {layer.weights.rows(), layer.weights.cols()}, b.data()));
    g.initializers.push_back(tensor(prefix + ".bias", {layer.bias.size()}, layer.bias.data()));
    const bool last = l + 1 == model.num_layers();
    const std::string linear = last ? "output" : prefix + ".linear";
    OnnxNode gemm =
        node(prefix + "/Gemm", "Gemm", {value, prefix + ".weight", prefix + ".bias"}, linear);
    gemm.attributes.push_back({"transB", kOnnxAttributeInt, 0.0F, 1, std::nullopt});
    g.nodes.push_back(std::move(gemm));
    value = linear;
    if (!last) {
      value = prefix + ".relu";
      g.nodes.push_back(node(prefix + "/Relu", "Relu", {linear}, value));
    }
  }
  return proto;
}

void save_onnx(const FloatMlp& model, bool physical_inputs, const std::filesystem::path& path) {
  const std::vector<std::uint8_t> bytes = encode_onnx_model(onnx_from_mlp(model, physical_inputs));
  write_file_atomically(path, std::as_bytes(std::span(bytes)));
}

}  // namespace acas::offline
