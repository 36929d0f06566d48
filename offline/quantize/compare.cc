#include "offline/quantize/compare.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "runtime/core/mlp/dispatch.h"
#include "runtime/core/mlp/engine.h"

namespace acas::offline {

namespace {

// The gap between the best and the second-best output: the top two for argmax, the bottom two
// for argmin.
double best_margin(const Eigen::VectorXf& q, mlp::OutputRule rule) {
  if (q.size() < 2) {
    return 0.0;
  }
  Eigen::VectorXf sorted = q;
  std::sort(sorted.data(), sorted.data() + sorted.size());
  const Eigen::Index n = sorted.size();
  return rule == mlp::OutputRule::kArgMax ? double(sorted[n - 1] - sorted[n - 2])
                                          : double(sorted[1] - sorted[0]);
}

const mlp::KernelOps& kernel_or_throw(const char* kernel) {
  const mlp::KernelOps* ops = nullptr;
  const mlp::DispatchStatus dispatch = mlp::select_kernel(kernel, mlp::detect_cpu_features(), &ops);
  if (dispatch != mlp::DispatchStatus::kOk) {
    throw std::runtime_error(std::string("kernel '") + (kernel ? kernel : "") +
                             "': " + mlp::to_string(dispatch));
  }
  return *ops;
}

}  // namespace

Eigen::MatrixXf run_int8(const QuantizedModel& quantized, const Eigen::MatrixXf& inputs,
                         const char* kernel) {
  if (inputs.rows() != quantized.input_dim()) {
    throw std::invalid_argument("run_int8: inputs have " + std::to_string(inputs.rows()) +
                                " rows; the model takes " + std::to_string(quantized.input_dim()));
  }
  const mlp::KernelOps& ops = kernel_or_throw(kernel);
  const mlp::ModelView view = quantized.view();
  std::vector<std::byte> arena(mlp::arena_bytes_needed(view, ops));
  mlp::Engine engine;
  const mlp::EngineStatus init = engine.init(view, ops, arena);
  if (init != mlp::EngineStatus::kOk) {
    throw std::runtime_error(std::string("the runtime engine refuses the model: ") +
                             mlp::to_string(init));
  }
  const Eigen::Index out = quantized.output_dim();
  Eigen::MatrixXf q(out, inputs.cols());
  // Columns are contiguous samples, i.e. the engine's rows.
  for (Eigen::Index b = 0; b < inputs.cols(); b += static_cast<Eigen::Index>(config::kMaxBatch)) {
    const Eigen::Index batch = std::min<Eigen::Index>(config::kMaxBatch, inputs.cols() - b);
    const mlp::EngineStatus status =
        engine.infer(std::span<const float>(inputs.col(b).data(),
                                            static_cast<std::size_t>(batch * inputs.rows())),
                     static_cast<std::size_t>(batch),
                     std::span<float>(q.col(b).data(), static_cast<std::size_t>(batch * out)));
    if (status != mlp::EngineStatus::kOk) {
      throw std::runtime_error(std::string("engine inference failed: ") + mlp::to_string(status));
    }
  }
  return q;
}

QuantizationReport compare(const FloatMlp& model, const QuantizedModel& quantized,
                           const Eigen::MatrixXf& inputs, const char* kernel) {
  if (quantized.input_dim() != model.input_dim() || quantized.output_dim() != model.output_dim() ||
      inputs.rows() != model.input_dim()) {
    throw std::invalid_argument(
        "compare: the float model, the quantized model and the inputs "
        "disagree on the input or output width");
  }
  QuantizationReport report;
  report.kernel = mlp::to_string(kernel_or_throw(kernel).id);
  report.samples = static_cast<std::size_t>(inputs.cols());
  const Eigen::Index out = model.output_dim();
  const Eigen::Index chunk = 4096;  // in chunks: bounded memory for large sets
  double error_sum = 0.0;
  for (Eigen::Index start = 0; start < inputs.cols(); start += chunk) {
    const Eigen::Index n = std::min(chunk, inputs.cols() - start);
    const Eigen::MatrixXf x = inputs.middleCols(start, n);
    const Eigen::MatrixXf q_float = model.forward(x);
    const Eigen::MatrixXf q_int8 = run_int8(quantized, x, kernel);
    for (Eigen::Index s = 0; s < n; ++s) {
      const Eigen::VectorXf diff = (q_int8.col(s) - q_float.col(s)).cwiseAbs();
      const double worst = diff.maxCoeff();
      error_sum += diff.cast<double>().sum();
      if (worst > report.max_abs_error) {
        report.max_abs_error = worst;
        report.worst_sample = static_cast<std::size_t>(start + s);
      }
      if (model.select(q_int8.col(s)) != model.select(q_float.col(s))) {
        ++report.disagreements;
        report.disagreement_margin =
            std::max(report.disagreement_margin, best_margin(q_float.col(s), model.rule()));
      }
    }
  }
  if (report.samples > 0) {
    report.mean_abs_error = error_sum / static_cast<double>(report.samples * out);
    report.agreement_rate =
        1.0 - static_cast<double>(report.disagreements) / static_cast<double>(report.samples);
  }
  return report;
}

Eigen::MatrixXf random_inputs(const InputNormalization& normalization, std::size_t count,
                              std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const Eigen::Index dim = normalization.lo.size();
  Eigen::MatrixXf x(dim, static_cast<Eigen::Index>(count));
  for (Eigen::Index s = 0; s < x.cols(); ++s) {
    for (Eigen::Index i = 0; i < dim; ++i) {
      std::uniform_real_distribution<float> value(normalization.lo[i], normalization.hi[i]);
      x(i, s) = std::min(value(rng), normalization.hi[i]);
    }
  }
  return x;
}

}  // namespace acas::offline
