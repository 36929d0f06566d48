// The float32 MLP of the offline toolchain: what training updates, what the NNet importer
// produces, what the quantizer calibrates on, and the oracle the int8 path is checked against.
//
// Shape: inputs -> normalisation -> (W x + b, ReLU) for every hidden layer -> W x + b (linear)
// -> per-output affine (y * scale + offset). Matrices hold one sample per column.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "runtime/core/mlp/model_view.h"

namespace acas::offline {

// Physical input -> normalised input, per input i: (clamp(x, lo, hi) - mean) / range.
// A NaN input carries no information and becomes the mean (normalised 0), as in the engine.
struct InputNormalization {
  Eigen::VectorXf lo, hi, mean, range;
};

// Network output -> reported value, per output o: y * scale + offset.
struct OutputAffine {
  Eigen::VectorXf scale, offset;
};

// One fully connected layer: y = weights * x + bias, weights is outputs x inputs.
struct DenseLayer {
  Eigen::MatrixXf weights;
  Eigen::VectorXf bias;
};

class FloatMlp {
 public:
  // Largest supported shape; a model file or NNet declaring more is rejected as absurd. Widths
  // fit the uint16 of the quantized model; the runtime's own, tighter limits are in
  // runtime/core/config/capacities.h and are checked when a model is quantized for flight.
  static constexpr std::size_t kMaxLayers = 64;
  static constexpr std::size_t kMaxWidth = 65535;

  FloatMlp() = default;
  // Throws std::invalid_argument unless the parts fit together (see validate()).
  FloatMlp(std::vector<DenseLayer> layers, InputNormalization input, OutputAffine output,
           mlp::OutputRule rule, std::uint16_t observation_version);

  // A network of the given dims (input width, then each layer's outputs) with weights drawn
  // He-uniform and zero biases, identity normalisation on [-1, 1] and identity output affine.
  static FloatMlp random(const std::vector<std::uint16_t>& dims, std::uint64_t seed,
                         mlp::OutputRule rule = mlp::OutputRule::kArgMax);

  // Throws std::invalid_argument naming the first inconsistency: no layers, a layer chain whose
  // widths do not match, vectors of the wrong length, non-finite values, lo > hi, range <= 0.
  void validate() const;

  Eigen::Index input_dim() const { return layers_.empty() ? 0 : layers_.front().weights.cols(); }
  Eigen::Index output_dim() const { return layers_.empty() ? 0 : layers_.back().weights.rows(); }
  std::size_t num_layers() const { return layers_.size(); }

  const std::vector<DenseLayer>& layers() const { return layers_; }
  // Mutable access for training; callers keep the shapes (validate() re-checks them).
  DenseLayer& layer(std::size_t index) { return layers_.at(index); }
  const InputNormalization& input() const { return input_; }
  const OutputAffine& output() const { return output_; }
  mlp::OutputRule rule() const { return rule_; }
  std::uint16_t observation_version() const { return observation_version_; }

  // inputs: input_dim() x samples, physical units. Returns the normalised inputs.
  Eigen::MatrixXf normalize(const Eigen::MatrixXf& inputs) const;

  // normalized: input_dim() x samples, already normalised. Returns the raw network outputs,
  // before the output affine: the quantities VNN-LIB properties of ACAS Xu are stated over.
  Eigen::MatrixXf forward_normalized(const Eigen::MatrixXf& normalized) const;

  // inputs: input_dim() x samples. Returns output_dim() x samples, after the output affine.
  Eigen::MatrixXf forward(const Eigen::MatrixXf& inputs) const;
  Eigen::VectorXf forward_one(const Eigen::VectorXf& input) const;

  // Every tensor on the way, for calibration: [0] the normalised inputs, [l + 1] the output of
  // layer l (post-ReLU for hidden layers, the raw linear output for the last, before the affine).
  std::vector<Eigen::MatrixXf> forward_layers(const Eigen::MatrixXf& inputs) const;

  // The advisory for one output vector under rule(): ties go to the lowest index, as in the engine.
  std::uint16_t select(const Eigen::VectorXf& q) const;

 private:
  std::vector<DenseLayer> layers_;
  InputNormalization input_;
  OutputAffine output_;
  mlp::OutputRule rule_ = mlp::OutputRule::kArgMax;
  std::uint16_t observation_version_ = 0;
};

}  // namespace acas::offline
