// Float oracle versus the int8 model as it flies: the int8 side runs through the runtime engine
// (acas::mlp::Engine) on the kernel select_kernel picks for this CPU.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <string>

#include "offline/model/float_mlp.h"
#include "offline/quantize/quantized_model.h"

namespace acas::offline {

struct QuantizationReport {
  std::size_t samples = 0;
  double max_abs_error = 0.0;   // max over samples and outputs of |Q_int8 - Q_float|
  double mean_abs_error = 0.0;  // mean over samples and outputs
  double agreement_rate = 0.0;  // share of samples where both pick the same action (rule)
  std::size_t disagreements = 0;
  std::size_t worst_sample = 0;  // column of the max error
  // The largest best-vs-second margin of the float network among the samples where the two pick
  // different actions (0 when none does): wherever the float margin exceeds it, they agree.
  double disagreement_margin = 0.0;
  std::string kernel;  // the runtime kernel that ran the int8 side
};

// inputs: input_dim() x samples, physical units. `kernel`: null or empty for the best kernel of
// this CPU, else a kernel name as --kernel takes it. Throws std::invalid_argument if the shapes
// disagree, std::runtime_error if the kernel or the engine refuses the model.
QuantizationReport compare(const FloatMlp& model, const QuantizedModel& quantized,
                           const Eigen::MatrixXf& inputs, const char* kernel = nullptr);

// The int8 model's outputs for inputs (input_dim() x samples, physical units) as the flight code
// computes them: through the runtime engine on `kernel` (null or empty: this CPU's best).
// Returns output_dim() x samples. Throws std::runtime_error if the kernel or engine refuses.
Eigen::MatrixXf run_int8(const QuantizedModel& quantized, const Eigen::MatrixXf& inputs,
                         const char* kernel = nullptr);

// count uniform random inputs, each input i in [lo[i], hi[i]] of the normalisation; the same seed
// gives the same matrix (std::mt19937_64, one column after the other).
Eigen::MatrixXf random_inputs(const InputNormalization& normalization, std::size_t count,
                              std::uint64_t seed);

}  // namespace acas::offline
