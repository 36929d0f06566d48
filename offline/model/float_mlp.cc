#include "offline/model/float_mlp.h"

#include <cmath>
#include <random>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>

#include "runtime/core/mlp/engine.h"

namespace acas::offline {
namespace {

[[noreturn]] void invalid(const std::string& what) {
  throw std::invalid_argument("invalid float MLP: " + what);
}

void check_vector(const Eigen::VectorXf& v, Eigen::Index size, const std::string& name) {
  if (v.size() != size) {
    invalid(name + " has " + std::to_string(v.size()) + " entries, expected " +
            std::to_string(size));
  }
  if (!v.allFinite()) {
    invalid(name + " holds a non-finite value");
  }
}

}  // namespace

FloatMlp::FloatMlp(std::vector<DenseLayer> layers, InputNormalization input, OutputAffine output,
                   mlp::OutputRule rule, std::uint16_t observation_version)
    : layers_(std::move(layers)),
      input_(std::move(input)),
      output_(std::move(output)),
      rule_(rule),
      observation_version_(observation_version) {
  validate();
}

FloatMlp FloatMlp::random(const std::vector<std::uint16_t>& dims, std::uint64_t seed,
                          mlp::OutputRule rule) {
  if (dims.size() < 2) {
    invalid("random() needs an input width and at least one layer");
  }
  std::mt19937_64 rng(seed);
  std::vector<DenseLayer> layers;
  for (std::size_t l = 0; l + 1 < dims.size(); ++l) {
    const float limit = std::sqrt(6.0F / static_cast<float>(dims[l]));
    std::uniform_real_distribution<float> weight(-limit, limit);
    DenseLayer layer{Eigen::MatrixXf(dims[l + 1], dims[l]), Eigen::VectorXf::Zero(dims[l + 1])};
    for (Eigen::Index i = 0; i < layer.weights.size(); ++i) {
      layer.weights.data()[i] = weight(rng);
    }
    layers.push_back(std::move(layer));
  }
  const Eigen::Index in = dims.front();
  const Eigen::Index out = dims.back();
  InputNormalization norm{Eigen::VectorXf::Constant(in, -1.0F), Eigen::VectorXf::Ones(in),
                          Eigen::VectorXf::Zero(in), Eigen::VectorXf::Ones(in)};
  OutputAffine affine{Eigen::VectorXf::Ones(out), Eigen::VectorXf::Zero(out)};
  return FloatMlp(std::move(layers), std::move(norm), std::move(affine), rule, 0);
}

void FloatMlp::validate() const {
  if (layers_.empty()) {
    invalid("no layers");
  }
  if (layers_.size() > kMaxLayers) {
    invalid(std::to_string(layers_.size()) + " layers, at most " + std::to_string(kMaxLayers));
  }
  for (std::size_t l = 0; l < layers_.size(); ++l) {
    const DenseLayer& layer = layers_[l];
    const std::string name = "layer " + std::to_string(l);
    if (layer.weights.rows() < 1 || layer.weights.cols() < 1 ||
        layer.weights.rows() > static_cast<Eigen::Index>(kMaxWidth) ||
        layer.weights.cols() > static_cast<Eigen::Index>(kMaxWidth)) {
      invalid(name + " is " + std::to_string(layer.weights.rows()) + " x " +
              std::to_string(layer.weights.cols()) + "; widths must be in [1, " +
              std::to_string(kMaxWidth) + "]");
    }
    if (l > 0 && layer.weights.cols() != layers_[l - 1].weights.rows()) {
      invalid(name + " takes " + std::to_string(layer.weights.cols()) + " inputs but layer " +
              std::to_string(l - 1) + " has " + std::to_string(layers_[l - 1].weights.rows()) +
              " outputs");
    }
    if (!layer.weights.allFinite()) {
      invalid(name + " weights hold a non-finite value");
    }
    check_vector(layer.bias, layer.weights.rows(), name + " bias");
  }
  const Eigen::Index in = input_dim();
  check_vector(input_.lo, in, "input lo");
  check_vector(input_.hi, in, "input hi");
  check_vector(input_.mean, in, "input mean");
  check_vector(input_.range, in, "input range");
  for (Eigen::Index i = 0; i < in; ++i) {
    if (input_.lo[i] > input_.hi[i]) {
      invalid("input " + std::to_string(i) + " has lo > hi");
    }
    if (!(input_.range[i] > 0.0F)) {
      invalid("input " + std::to_string(i) + " has a range that is not positive");
    }
  }
  check_vector(output_.scale, output_dim(), "output scale");
  check_vector(output_.offset, output_dim(), "output offset");
  if (rule_ != mlp::OutputRule::kArgMax && rule_ != mlp::OutputRule::kArgMin) {
    invalid("unknown output rule");
  }
}

Eigen::MatrixXf FloatMlp::normalize(const Eigen::MatrixXf& inputs) const {
  if (inputs.rows() != input_dim()) {
    throw std::invalid_argument("inputs have " + std::to_string(inputs.rows()) +
                                " rows, the network takes " + std::to_string(input_dim()));
  }
  const Eigen::Index n = inputs.cols();
  const Eigen::ArrayXXf mean = input_.mean.replicate(1, n);
  const Eigen::ArrayXXf known = inputs.array().isNaN().select(mean, inputs.array());
  const Eigen::ArrayXXf clamped =
      known.max(input_.lo.replicate(1, n).array()).min(input_.hi.replicate(1, n).array());
  return ((clamped - mean) / input_.range.replicate(1, n).array()).matrix();
}

std::vector<Eigen::MatrixXf> FloatMlp::forward_layers(const Eigen::MatrixXf& inputs) const {
  std::vector<Eigen::MatrixXf> tensors;
  tensors.reserve(layers_.size() + 1);
  tensors.push_back(normalize(inputs));
  for (std::size_t l = 0; l < layers_.size(); ++l) {
    const DenseLayer& layer = layers_[l];
    Eigen::MatrixXf y = layer.weights * tensors.back();
    y.colwise() += layer.bias;
    if (l + 1 < layers_.size()) {
      y = y.cwiseMax(0.0F);
    }
    tensors.push_back(std::move(y));
  }
  return tensors;
}

Eigen::MatrixXf FloatMlp::forward_normalized(const Eigen::MatrixXf& normalized) const {
  Eigen::MatrixXf h = normalized;
  for (std::size_t l = 0; l < layers_.size(); ++l) {
    const DenseLayer& layer = layers_[l];
    Eigen::MatrixXf y = layer.weights * h;
    y.colwise() += layer.bias;
    h = l + 1 < layers_.size() ? Eigen::MatrixXf(y.cwiseMax(0.0F)) : std::move(y);
  }
  return h;
}

Eigen::MatrixXf FloatMlp::forward(const Eigen::MatrixXf& inputs) const {
  const Eigen::MatrixXf h = forward_normalized(normalize(inputs));
  return ((h.array().colwise() * output_.scale.array()).colwise() + output_.offset.array())
      .matrix();
}

Eigen::VectorXf FloatMlp::forward_one(const Eigen::VectorXf& input) const {
  return forward(input);
}

std::uint16_t FloatMlp::select(const Eigen::VectorXf& q) const {
  return mlp::select_output(std::span<const float>(q.data(), static_cast<std::size_t>(q.size())),
                            rule_);
}

}  // namespace acas::offline
