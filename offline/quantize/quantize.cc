#include "offline/quantize/quantize.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

#include "offline/common/eigen_threads.h"
#include "offline/quantize/compare.h"
#include "offline/quantize/fixed_point.h"
#include "runtime/core/config/capacities.h"
#include "runtime/core/mlp/engine.h"
#include "runtime/core/mlp/model_view.h"
#include "runtime/core/mlp/requantize.h"

namespace acas::offline {
namespace {

// The integer grid of one precision (runtime/core/mlp/model_view.h).
struct Grid {
  mlp::Precision precision;
  double weight_max;  // and first-layer inputs
  double act_max;     // hidden activations
  double bias_max;
};

Grid grid_for(mlp::Precision precision) {
  const double bias = mlp::max_abs_bias(precision);
  return precision == mlp::Precision::kInt16
             ? Grid{precision, mlp::kMaxAbsWeight16, mlp::kMaxActivation16, bias}
             : Grid{precision, mlp::kMaxAbsWeight, mlp::kMaxActivation, bias};
}

void check_capacity(const FloatMlp& model, const Eigen::MatrixXf& calibration) {
  model.validate();
  if (model.num_layers() > config::kMaxLayers) {
    throw std::invalid_argument("model has " + std::to_string(model.num_layers()) +
                                " layers; the runtime holds at most " +
                                std::to_string(config::kMaxLayers));
  }
  const auto too_wide = [](Eigen::Index w) {
    return w > static_cast<Eigen::Index>(config::kMaxWidth);
  };
  for (std::size_t l = 0; l < model.num_layers(); ++l) {
    const Eigen::MatrixXf& w = model.layers()[l].weights;
    if (too_wide(w.rows()) || too_wide(w.cols())) {
      throw std::invalid_argument("layer " + std::to_string(l) + " is " + std::to_string(w.rows()) +
                                  " x " + std::to_string(w.cols()) + "; the runtime's widest is " +
                                  std::to_string(config::kMaxWidth));
    }
  }
  if (calibration.rows() != model.input_dim() || calibration.cols() < 1) {
    throw std::invalid_argument("calibration set is " + std::to_string(calibration.rows()) + " x " +
                                std::to_string(calibration.cols()) + "; expected " +
                                std::to_string(model.input_dim()) + " x (at least 1) samples");
  }
}

// The activation that maps to 255 for a hidden layer's post-ReLU outputs.
double calibration_value(const Eigen::Ref<const Eigen::MatrixXf>& activations,
                         const QuantizeOptions& options) {
  const double max = activations.maxCoeff();
  if (options.activation == ActivationCalibration::kMax || max <= 0.0) {
    return max;
  }
  if (!(options.percentile > 0.0 && options.percentile <= 100.0)) {
    throw std::invalid_argument("percentile must be in (0, 100]");
  }
  std::vector<float> positive;
  positive.reserve(static_cast<std::size_t>(activations.size()));
  for (Eigen::Index c = 0; c < activations.cols(); ++c) {
    for (Eigen::Index r = 0; r < activations.rows(); ++r) {
      if (activations(r, c) > 0.0F) {
        positive.push_back(activations(r, c));
      }
    }
  }
  const auto rank = static_cast<std::size_t>(
      std::ceil(options.percentile / 100.0 * static_cast<double>(positive.size())));
  const std::size_t k = std::clamp<std::size_t>(rank, 1, positive.size()) - 1;
  std::nth_element(positive.begin(), positive.begin() + static_cast<std::ptrdiff_t>(k),
                   positive.end());
  return positive[k];
}

// Per-channel output steps of a hidden layer: the channel's calibration value c[o] blended with
// the tensor's C as c[o]^a * C^(1-a) (a = options.channel_equalization), mapped to 255.
Eigen::VectorXd activation_scales(const Eigen::MatrixXf& act, const QuantizeOptions& options,
                                  double act_max, LayerQuantization& info) {
  if (!(options.channel_equalization >= 0.0 && options.channel_equalization <= 1.0)) {
    throw std::invalid_argument("channel_equalization must be in [0, 1]");
  }
  if (!(options.activation_headroom >= 1.0)) {
    throw std::invalid_argument("activation_headroom must be at least 1");
  }
  const double tensor_value = calibration_value(act, options) * options.activation_headroom;
  info.calibration_value = tensor_value;
  info.calibration_max = act.maxCoeff();
  const double reference = tensor_value > 0.0 ? tensor_value : 1.0;
  // A channel per column, so that each is read contiguously.
  const Eigen::MatrixXf channels = act.transpose();
  Eigen::VectorXd scale(act.rows());
  Eigen::Index saturated = 0;
  for (Eigen::Index o = 0; o < act.rows(); ++o) {
    const double channel =
        calibration_value(channels.col(o), options) * options.activation_headroom;
    const double value = channel > 0.0
                             ? std::pow(channel, options.channel_equalization) *
                                   std::pow(reference, 1.0 - options.channel_equalization)
                             : reference;  // never active on the calibration set: any step will do
    scale[o] = value / act_max;
    saturated += (channels.col(o).array().cast<double>() > (act_max + 0.5) * scale[o]).count();
  }
  info.output_scale = scale;
  info.saturated_fraction = static_cast<double>(saturated) / static_cast<double>(act.size());
  return scale;
}

double quantize_weight(double w, double scale, const Grid& grid) {
  return std::clamp(std::round(w / scale), -grid.weight_max, grid.weight_max);
}

// Weight (o, i) of the layer in its precision's storage.
void set_weight(QuantizedLayer& ql, const Grid& grid, std::size_t index, double q) {
  if (grid.precision == mlp::Precision::kInt16) {
    ql.weights16[index] = static_cast<std::int16_t>(q);
  } else {
    ql.weights[index] = static_cast<std::int8_t>(q);
  }
}

Eigen::MatrixXd quantized_inputs(const QuantizedModel& q, const Eigen::MatrixXf& inputs) {
  Eigen::MatrixXd x(inputs.rows(), inputs.cols());
  for (Eigen::Index s = 0; s < inputs.cols(); ++s) {
    for (Eigen::Index i = 0; i < inputs.rows(); ++i) {
      const auto k = static_cast<std::size_t>(i);
      x(i, s) = q.precision == mlp::Precision::kInt16
                    ? mlp::quantize_input16(inputs(i, s), q.input_lo[k], q.input_hi[k],
                                            q.input_mean[k], q.input_range[k], q.input_scale)
                    : mlp::quantize_input(inputs(i, s), q.input_lo[k], q.input_hi[k],
                                          q.input_mean[k], q.input_range[k], q.input_scale);
    }
  }
  return x;
}

Eigen::MatrixXd quantized_weights(const QuantizedLayer& ql) {
  Eigen::MatrixXd w(ql.outputs, ql.inputs);
  for (Eigen::Index o = 0; o < w.rows(); ++o) {
    for (Eigen::Index i = 0; i < w.cols(); ++i) {
      const auto k = static_cast<std::size_t>(o * w.cols() + i);
      w(o, i) = ql.weights16.empty() ? double(ql.weights[k]) : double(ql.weights16[k]);
    }
  }
  return w;
}

// The hidden layer's outputs, by the runtime's own requantization.
Eigen::MatrixXd requantize(const Eigen::MatrixXd& acc, const QuantizedLayer& ql,
                           mlp::Precision precision) {
  Eigen::MatrixXd y(acc.rows(), acc.cols());
  for (Eigen::Index s = 0; s < acc.cols(); ++s) {
    for (Eigen::Index o = 0; o < acc.rows(); ++o) {
      const auto k = static_cast<std::size_t>(o);
      const auto a = static_cast<std::int32_t>(acc(o, s));
      y(o, s) = precision == mlp::Precision::kInt16
                    ? mlp::requantize_relu16(a, ql.multiplier[k], ql.shift[k])
                    : mlp::requantize_relu(a, ql.multiplier[k], ql.shift[k]);
    }
  }
  return y;
}

// Least-squares refit of a layer to the inputs the runtime really gives it: the weights (per
// input step) and bias that map the quantized inputs x_q closest to the float pre-activations
// (ridge-damped). Upstream quantization error is thereby compensated where it can be.
void refit(const DenseLayer& layer, const Eigen::MatrixXf& float_input, const Eigen::MatrixXd& x_q,
           Eigen::MatrixXd& w, Eigen::VectorXd& bias) {
  Eigen::MatrixXd z = (layer.weights * float_input).cast<double>();
  z.colwise() += layer.bias.cast<double>();
  const auto n = static_cast<double>(x_q.cols());
  const Eigen::VectorXd mean_x = x_q.rowwise().mean();
  const Eigen::VectorXd mean_z = z.rowwise().mean();
  const Eigen::MatrixXd xc = x_q.colwise() - mean_x;
  const Eigen::MatrixXd zc = z.colwise() - mean_z;
  Eigen::MatrixXd h = xc * xc.transpose() / n;
  const double damp = 1e-3 * h.diagonal().mean() + 1e-12;
  for (Eigen::Index i = 0; i < h.rows(); ++i) {
    if (h(i, i) == 0.0) {
      h(i, i) = 1.0;  // a constant input: its weight stays as it was (bias absorbs it)
    }
  }
  h.diagonal().array() += damp;
  const Eigen::MatrixXd zx = zc * xc.transpose() / n + damp * w;  // ridge towards the original
  w = h.llt().solve(zx.transpose()).transpose();
  bias = mean_z - w * mean_x;
}

// GPTQ (Frantar et al., "GPTQ: Accurate Post-Training Quantization for Generative Pre-trained
// Transformers", 2023; the Optimal Brain Quantization update): rounds the columns of w (real
// weight per input step) one after the other onto each row's grid t[o] * [-127, 127], and moves
// each column's rounding error onto the columns not yet rounded, weighted by the inverse of the
// calibration inputs' second moment H = x x^T / N, so that w_q x stays close to w x on the
// inputs this layer really receives. Rows stay independent; per-row scales are unchanged.
void round_with_error_feedback(const Eigen::MatrixXd& w_in,
                               const std::vector<double>& channel_scale, const Eigen::MatrixXd& x,
                               bool act_order, const Grid& grid, QuantizedLayer& ql) {
  const Eigen::Index n = w_in.cols();
  // act_order (GPTQ's "act-order"): round the inputs with the largest second moment first,
  // while the most columns remain to absorb their error.
  std::vector<Eigen::Index> order(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    order[static_cast<std::size_t>(i)] = i;
  }
  const Eigen::VectorXd energy = x.rowwise().squaredNorm();
  if (act_order) {
    std::stable_sort(order.begin(), order.end(),
                     [&](Eigen::Index a, Eigen::Index b) { return energy[a] > energy[b]; });
  }
  Eigen::MatrixXd w(w_in.rows(), n);
  Eigen::MatrixXd xp(n, x.cols());
  for (Eigen::Index i = 0; i < n; ++i) {
    w.col(i) = w_in.col(order[static_cast<std::size_t>(i)]);
    xp.row(i) = x.row(order[static_cast<std::size_t>(i)]);
  }
  // The lower half by a rank update (half the products of xp xp^T); the integer sums are exact
  // in double (|x| <= 32767, so below 2^53 up to 8 million samples), hence the same either way.
  Eigen::MatrixXd lower = Eigen::MatrixXd::Zero(n, n);
  lower.selfadjointView<Eigen::Lower>().rankUpdate(xp);
  Eigen::MatrixXd h = lower.selfadjointView<Eigen::Lower>();
  h /= static_cast<double>(x.cols());
  const double damp = 0.01 * h.diagonal().mean() + 1e-12;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (h(i, i) == 0.0) {
      h(i, i) = 1.0;  // an input that is always 0: its weights never matter
    }
  }
  h.diagonal().array() += damp;
  const Eigen::MatrixXd h_inv = h.llt().solve(Eigen::MatrixXd::Identity(n, n));
  const Eigen::MatrixXd u = h_inv.llt().matrixU();  // h_inv = u^T u
  const Eigen::Map<const Eigen::VectorXd> t(channel_scale.data(), w.rows());
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::VectorXd q =
        (w.col(i).array() / t.array()).round().min(grid.weight_max).max(-grid.weight_max);
    const Eigen::VectorXd error = (w.col(i).array() - q.array() * t.array()) / u(i, i);
    if (i + 1 < n) {
      w.rightCols(n - i - 1).noalias() -= error * u.row(i).tail(n - i - 1);
    }
    const Eigen::Index col = order[static_cast<std::size_t>(i)];
    for (Eigen::Index o = 0; o < w.rows(); ++o) {
      set_weight(ql, grid, static_cast<std::size_t>(o * n + col), q[o]);
    }
  }
}

// A LayerView of an int16 layer's weights and biases, for row_accumulator_bound.
mlp::LayerView row_view(const QuantizedLayer& ql) {
  mlp::LayerView v;
  v.inputs = ql.inputs;
  v.outputs = ql.outputs;
  v.weights16 = ql.weights16.data();
  v.bias = ql.bias.data();
  return v;
}

// Precision::kInt16: the smallest step t[o] that keeps row o's worst-case partial sum within
// int32 (row_accumulator_bound) for the real weights w (per input step) and bias b, with room
// for each weight's rounding (half a step, counted as a whole one).
double bounded_step(const Eigen::Ref<const Eigen::RowVectorXd>& w, double b, bool first_layer) {
  const double positive = w.cwiseMax(0.0).sum();
  const double negative = -w.cwiseMin(0.0).sum();
  const double spread = first_layer ? positive + negative : std::max(positive, negative);
  const double room =
      double(mlp::kMaxAccumulator) - double(mlp::kMaxActivation16) * (double(w.size()) + 1.0) - 1.0;
  return (std::abs(b) + double(mlp::kMaxActivation16) * spread) / room;
}

// Precision::kInt16: a row whose rounded weights (GPTQ may move them by more than half a step)
// still break the bound is rounded again to the nearest step of a step made just large enough.
void enforce_row_bounds(const Eigen::MatrixXd& w, const Eigen::VectorXd& bias, bool first_layer,
                        const Grid& grid, std::vector<double>& channel_scale, QuantizedLayer& ql) {
  for (Eigen::Index o = 0; o < w.rows(); ++o) {
    const auto k = static_cast<std::size_t>(o);
    for (int attempt = 0; attempt < 8; ++attempt) {
      const std::int64_t bound = mlp::row_accumulator_bound(row_view(ql), k, first_layer);
      if (bound <= mlp::kMaxAccumulator) {
        break;
      }
      double& t = channel_scale[k];
      t *= double(bound) / double(mlp::kMaxAccumulator) * 1.001;
      for (Eigen::Index i = 0; i < w.cols(); ++i) {
        set_weight(ql, grid, static_cast<std::size_t>(o * w.cols() + i),
                   quantize_weight(w(o, i), t, grid));
      }
      ql.bias[k] = static_cast<std::int32_t>(
          std::clamp<double>(std::round(bias[o] / t), -grid.bias_max, grid.bias_max));
    }
  }
}

// Empirical bias correction (Nagel et al., "Data-Free Quantization", 2019, section 4.2, with
// the expectation taken over the calibration set): the mean difference between the runtime's
// accumulator (in real units) and the float pre-activation, computed on what the runtime
// actually feeds this layer, is removed from the bias, so no channel carries a systematic error
// into the next layer or into the outputs.
void correct_bias(const DenseLayer& layer, const Eigen::MatrixXf& float_input,
                  const std::vector<double>& channel_scale, const Grid& grid, bool first_layer,
                  Eigen::MatrixXd& acc, QuantizedLayer& ql, LayerQuantization& info) {
  Eigen::MatrixXd reference = (layer.weights * float_input).cast<double>();
  reference.colwise() += layer.bias.cast<double>();
  // Each row's error summed over the samples in their order, a column at a time: the matrices are
  // column-major, and a row at a time would stride through them.
  Eigen::VectorXd error_sum = Eigen::VectorXd::Zero(acc.rows());
  for (Eigen::Index s = 0; s < acc.cols(); ++s) {
    for (Eigen::Index o = 0; o < acc.rows(); ++o) {
      error_sum[o] += acc(o, s) * channel_scale[static_cast<std::size_t>(o)] - reference(o, s);
    }
  }
  Eigen::VectorXd change(acc.rows());
  for (Eigen::Index o = 0; o < acc.rows(); ++o) {
    const auto k = static_cast<std::size_t>(o);
    const double t = channel_scale[k];
    const double error = error_sum[o] / static_cast<double>(acc.cols());
    const double steps = std::round(error / t);
    double corrected = std::clamp<double>(ql.bias[k] - steps, -grid.bias_max, grid.bias_max);
    if (grid.precision == mlp::Precision::kInt16) {
      // The corrected bias must keep the row's int32 bound (model_view.h); else it stays.
      const std::int32_t before = ql.bias[k];
      ql.bias[k] = static_cast<std::int32_t>(corrected);
      if (mlp::row_accumulator_bound(row_view(ql), o, first_layer) > mlp::kMaxAccumulator) {
        corrected = before;
      }
      ql.bias[k] = before;
    }
    change[o] = corrected - ql.bias[k];
    info.bias_correction_steps =
        std::max(info.bias_correction_steps, std::abs(corrected - ql.bias[k]));
    ql.bias[k] = static_cast<std::int32_t>(corrected);
  }
  acc.colwise() += change;
}

// The same network with each input's normalisation re-centred on its box: mean' = (lo + hi) / 2,
// range' = (hi - lo) / 2, so that clamp(x, lo, hi) normalises onto [-1, 1] exactly and every
// input spends all 255 int8 levels on its own span (with the model's own mean/range, one shared
// input_scale is set by the widest input and the others use a fraction of the levels: the input
// rounding alone cost about 1 % agreement on ACAS Xu). The change is folded exactly (in double,
// then rounded once to float) into the first layer:
//   (x - m) / r = (x - m') / r' * (r' / r) + (m' - m) / r
//   W (x - m) / r + b = (W diag(r' / r)) (x - m') / r' + (b + W (m' - m) / r).
// Inputs with lo == hi keep their normalisation (they are constant after the clamp).
FloatMlp recentred(const FloatMlp& model) {
  InputNormalization norm = model.input();
  std::vector<DenseLayer> layers = model.layers();
  const Eigen::MatrixXd w = layers.front().weights.cast<double>();
  Eigen::VectorXd b = layers.front().bias.cast<double>();
  Eigen::MatrixXd w_new = w;
  for (Eigen::Index i = 0; i < norm.lo.size(); ++i) {
    const double lo = norm.lo[i];
    const double hi = norm.hi[i];
    if (!(hi > lo)) {
      continue;
    }
    const double mean = 0.5 * (lo + hi);
    const double range = 0.5 * (hi - lo);
    const double old_mean = norm.mean[i];
    const double old_range = norm.range[i];
    w_new.col(i) = w.col(i) * (range / old_range);
    b += w.col(i) * ((mean - old_mean) / old_range);
    norm.mean[i] = static_cast<float>(mean);
    norm.range[i] = static_cast<float>(range);
  }
  layers.front().weights = w_new.cast<float>();
  layers.front().bias = b.cast<float>();
  return FloatMlp(std::move(layers), std::move(norm), model.output(), model.rule(),
                  model.observation_version());
}

// Multiply-adds of one input through the network.
double macs_per_input(const FloatMlp& model) {
  double macs = 0.0;
  for (const DenseLayer& layer : model.layers()) {
    macs += double(layer.weights.size());
  }
  return macs;
}

// The columns a budget of multiply-adds affords, never fewer than `floor`.
Eigen::Index affordable_columns(const FloatMlp& model, double mac_budget, Eigen::Index floor) {
  return std::max(floor, static_cast<Eigen::Index>(mac_budget / macs_per_input(model)));
}

// `keep` evenly spaced indices of [0, n), keep <= n.
std::vector<Eigen::Index> evenly_spaced(Eigen::Index n, Eigen::Index keep) {
  std::vector<Eigen::Index> columns(static_cast<std::size_t>(keep));
  for (Eigen::Index c = 0; c < keep; ++c) {
    columns[static_cast<std::size_t>(c)] = c * n / keep;
  }
  return columns;
}

// What every candidate of a search shares: the network as quantized (re-centred or not), the
// calibration inputs and the float network's layer inputs on them.
struct CalibrationPass {
  FloatMlp model;
  Eigen::MatrixXf calibration;
  std::vector<Eigen::MatrixXf> tensors;
};

CalibrationPass calibration_pass(const FloatMlp& model, Eigen::MatrixXf calibration,
                                 const QuantizeOptions& options) {
  FloatMlp quantized = options.recenter_inputs ? recentred(model) : model;
  std::vector<Eigen::MatrixXf> tensors = quantized.forward_layers(calibration);
  return {std::move(quantized), std::move(calibration), std::move(tensors)};
}

// The same pass on evenly spaced columns of it (the layer inputs are copied, not recomputed, so
// they are the very values the whole pass has).
CalibrationPass column_subset(const CalibrationPass& pass, Eigen::Index keep) {
  const std::vector<Eigen::Index> columns = evenly_spaced(pass.calibration.cols(), keep);
  CalibrationPass subset{pass.model, pass.calibration(Eigen::all, columns), {}};
  for (const Eigen::MatrixXf& tensor : pass.tensors) {
    subset.tensors.emplace_back(tensor(Eigen::all, columns));
  }
  return subset;
}

QuantizedModel quantize_once(const CalibrationPass& pass, const QuantizeOptions& options,
                             mlp::Precision precision, QuantizeDiagnostics* diagnostics) {
  const Grid grid = grid_for(precision);
  const FloatMlp& model = pass.model;
  const Eigen::MatrixXf& calibration = pass.calibration;
  const std::vector<Eigen::MatrixXf>& tensors = pass.tensors;
  QuantizeDiagnostics diag;

  QuantizedModel q;
  const InputNormalization& norm = model.input();
  q.input_lo.assign(norm.lo.begin(), norm.lo.end());
  q.input_hi.assign(norm.hi.begin(), norm.hi.end());
  q.input_mean.assign(norm.mean.begin(), norm.mean.end());
  q.input_range.assign(norm.range.begin(), norm.range.end());
  q.rule = model.rule();
  q.precision = precision;
  q.observation_version = model.observation_version();

  // The runtime holds the input scale as a float; the chain of scales starts from that value.
  double max_input = tensors.front().cwiseAbs().maxCoeff();
  if (!(max_input > 0.0)) {
    max_input = 1.0;  // every calibration input sits at its mean: any scale is exact
  }
  q.input_scale = static_cast<float>(max_input / grid.weight_max);
  // Real value of one step of each input of the current layer.
  Eigen::VectorXd s_in = Eigen::VectorXd::Constant(model.input_dim(), q.input_scale);
  // The calibration set as the runtime sees it, layer after layer (exact integers in doubles).
  Eigen::MatrixXd x_q = quantized_inputs(q, calibration);

  const std::size_t num_layers = model.num_layers();
  for (std::size_t l = 0; l < num_layers; ++l) {
    const DenseLayer& layer = model.layers()[l];
    const bool hidden = l + 1 < num_layers;
    const bool first = l == 0;
    LayerQuantization info;
    info.input_scale = s_in;

    Eigen::VectorXd s_out;
    if (hidden) {
      s_out = activation_scales(tensors[l + 1], options, grid.act_max, info);
    }

    // Real weights times the step of their input: the accumulator is sum_i wq[o,i] * xq[i]
    // in units of the channel scale t[o].
    Eigen::MatrixXd w = layer.weights.cast<double>() * s_in.asDiagonal();
    Eigen::VectorXd bias = layer.bias.cast<double>();
    if (options.refit && l > 0) {
      refit(layer, tensors[l], x_q, w, bias);
    }
    QuantizedLayer ql;
    ql.inputs = static_cast<std::uint16_t>(layer.weights.cols());
    ql.outputs = static_cast<std::uint16_t>(layer.weights.rows());
    const std::size_t count = std::size_t{ql.inputs} * ql.outputs;
    if (precision == mlp::Precision::kInt16) {
      ql.weights16.resize(count);
    } else {
      ql.weights.resize(count);
    }
    for (Eigen::Index o = 0; o < w.rows(); ++o) {
      const double max_w = w.row(o).cwiseAbs().maxCoeff();
      double t = max_w > 0.0 ? max_w / grid.weight_max : s_in.maxCoeff() / grid.weight_max;
      if (precision == mlp::Precision::kInt16) {
        t = std::max(t, bounded_step(w.row(o), bias[o], first));
      }
      const double b = bias[o];
      double b_steps = b / t;
      if (std::abs(b_steps) > grid.bias_max) {
        switch (options.bias_overflow) {
          case BiasOverflow::kWidenWeightScale:
            t = std::abs(b) / (grid.bias_max - 1);
            b_steps = b / t;
            ++info.widened_channels;
            break;
          case BiasOverflow::kClamp:
            b_steps = std::clamp<double>(b_steps, -grid.bias_max, grid.bias_max);
            ++info.clamped_biases;
            break;
          case BiasOverflow::kThrow:
            throw std::invalid_argument(
                "layer " + std::to_string(l) + " channel " + std::to_string(o) + ": bias " +
                std::to_string(b) + " needs " + std::to_string(b_steps) +
                " steps, more than the runtime's " + std::to_string(grid.bias_max));
        }
      }
      info.channel_scale.push_back(t);
      for (Eigen::Index i = 0; i < w.cols(); ++i) {
        set_weight(ql, grid, static_cast<std::size_t>(o * w.cols() + i),
                   quantize_weight(w(o, i), t, grid));
      }
      ql.bias.push_back(static_cast<std::int32_t>(
          std::clamp<double>(std::round(b_steps), -grid.bias_max, grid.bias_max)));
    }
    if (options.weight_rounding == WeightRounding::kErrorFeedback) {
      round_with_error_feedback(w, info.channel_scale, x_q, options.gptq_act_order, grid, ql);
    }
    if (precision == mlp::Precision::kInt16) {
      enforce_row_bounds(w, bias, first, grid, info.channel_scale, ql);
    }
    for (Eigen::Index o = 0; o < w.rows(); ++o) {
      const double t = info.channel_scale[static_cast<std::size_t>(o)];
      if (hidden) {
        const FixedMultiplier fixed = encode_multiplier(t / s_out[o]);
        info.dead_channels += fixed.multiplier == 0 ? 1 : 0;
        ql.multiplier.push_back(fixed.multiplier);
        ql.shift.push_back(fixed.shift);
      } else {
        ql.out_scale.push_back(static_cast<float>(t * model.output().scale[o]));
        ql.out_offset.push_back(model.output().offset[o]);
      }
    }
    // The accumulators the runtime computes on the calibration set (exact: |acc| < 2^31).
    Eigen::MatrixXd acc = quantized_weights(ql) * x_q;
    acc.colwise() += Eigen::Map<const Eigen::VectorXi>(ql.bias.data(), ql.outputs).cast<double>();
    if (options.bias_correction) {
      correct_bias(layer, tensors[l], info.channel_scale, grid, first, acc, ql, info);
    }
    if (hidden) {
      x_q = requantize(acc, ql, precision);
    }
    diag.clamped_biases += info.clamped_biases;
    diag.widened_channels += info.widened_channels;
    diag.layers.push_back(std::move(info));
    q.layers.push_back(std::move(ql));
    s_in = s_out;
  }
  if (diagnostics != nullptr) {
    *diagnostics = std::move(diag);
  }
  return q;
}

// The validation set that scores candidates and decides the precision: uniform random inputs in
// [lo, hi] with the float network's advisories. Its size is bounded by a budget of multiply-adds
// (QuantizeOptions::search_mac_budget), so that the search costs about the same on every
// network: the paper's 25 -> 7 x 512 -> 9 network gets about 4,300 inputs, ACAS Xu all 20,000.
class Validation {
 public:
  Validation(const FloatMlp& model, const QuantizeOptions& options) : model_(model) {
    const auto affordable =
        static_cast<std::size_t>(options.search_mac_budget / macs_per_input(model));
    const std::size_t count = std::clamp<std::size_t>(
        affordable, kMinSamples, std::max(options.search_samples, kMinSamples));
    inputs_ = random_inputs(model.input(), count, options.search_seed);
    float_out_ = model.forward(inputs_);
    expected_.resize(static_cast<std::size_t>(float_out_.cols()));
    for (Eigen::Index s = 0; s < float_out_.cols(); ++s) {
      expected_[static_cast<std::size_t>(s)] = model.select(float_out_.col(s));
    }
  }

  struct Score {
    double agreement = -1.0;
    double max_abs_error = 0.0;
    // More agreement wins; at equal agreement the smaller worst error (a clipped activation).
    bool better_than(const Score& other) const {
      return agreement > other.agreement ||
             (agreement == other.agreement && max_abs_error < other.max_abs_error);
    }
  };

  // Scored as it flies: through the runtime engine (every kernel gives the same bits).
  Score score(const QuantizedModel& q) const {
    const Eigen::MatrixXf out = run_int8(q, inputs_);
    std::size_t agree = 0;
    for (Eigen::Index s = 0; s < out.cols(); ++s) {
      agree += model_.select(out.col(s)) == expected_[static_cast<std::size_t>(s)] ? 1 : 0;
    }
    return Score{static_cast<double>(agree) / static_cast<double>(out.cols()),
                 double((out - float_out_).cwiseAbs().maxCoeff())};
  }

  std::size_t size() const { return expected_.size(); }

 private:
  static constexpr std::size_t kMinSamples = 2'000;
  const FloatMlp& model_;
  Eigen::MatrixXf inputs_;
  Eigen::MatrixXf float_out_;
  std::vector<std::uint16_t> expected_;
};

// QuantizeOptions::search. The agreement of the int8 advisory with the float one is very
// sensitive to the settings on ACAS Xu (most uniform inputs are near-ties between two
// advisories; 3_3 ranges from 58 % to 98 % over reasonable settings) and the best setting differs
// between networks, so each model gets the best of a small grid, scored on its own validation
// set. Ties keep the earlier candidate. The int16 grid is smaller: with 2^15 activation steps the
// percentile and the equalization matter far less (measured: within 0.02 % on ACAS Xu).
std::vector<QuantizeOptions> search_grid(const QuantizeOptions& options, mlp::Precision precision) {
  if (!options.search) {
    return {options};
  }
  // int16 trades resolution it has to spare for headroom instead of clipping at a percentile:
  // a clipped activation is the largest error a sample can get (measured on ACAS Xu: max |dQ|
  // 12 and 60 at the 99.99th percentile).
  const bool wide = precision == mlp::Precision::kInt16;
  const std::vector<double> percentiles =
      wide ? std::vector<double>{100.0} : std::vector<double>{100.0, 99.99, 99.9};
  const std::vector<double> headrooms =
      wide ? std::vector<double>{1.0, 2.0, 4.0} : std::vector<double>{1.0};
  const std::vector<double> equalizations =
      wide ? std::vector<double>{0.5, 1.0} : std::vector<double>{0.25, 0.5, 0.75, 1.0};
  std::vector<QuantizeOptions> grid;
  for (const double percentile : percentiles) {
    for (const double headroom : headrooms) {
      for (const double equalization : equalizations) {
        for (const bool bias_correction : {false, true}) {
          QuantizeOptions c = options;
          c.search = false;
          c.activation =
              percentile < 100.0 ? ActivationCalibration::kPercentile : ActivationCalibration::kMax;
          c.percentile = percentile;
          c.activation_headroom = headroom;
          c.channel_equalization = equalization;
          c.bias_correction = bias_correction;
          c.weight_rounding = WeightRounding::kErrorFeedback;  // better than nearest everywhere
          grid.push_back(c);
        }
      }
    }
  }
  return grid;
}

struct Candidate {
  QuantizedModel model;
  QuantizeDiagnostics diagnostics;
  Validation::Score score;
};

// Every setting quantized on `pass` and scored, in the grid's order. The settings run on
// OpenMP's threads; inside a parallel region Eigen's products run on one thread, and those of a
// candidate are exact (integers in doubles) or the same single-threaded float products whatever
// the thread count, so the result does not depend on it. The first error, in grid order, is
// rethrown.
std::vector<Candidate> quantize_candidates(const CalibrationPass& pass,
                                           const std::vector<QuantizeOptions>& grid,
                                           mlp::Precision precision, const Validation& validation) {
  const auto n = static_cast<std::ptrdiff_t>(grid.size());
  std::vector<Candidate> candidates(grid.size());
  std::vector<std::exception_ptr> errors(grid.size());
#if defined(_OPENMP)
#pragma omp parallel for schedule(dynamic, 1)
#endif
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    try {
      Candidate& c = candidates[k];
      c.model = quantize_once(pass, grid[k], precision, &c.diagnostics);
      c.diagnostics.chosen = grid[k];
      c.score = validation.score(c.model);
    } catch (...) {
      errors[k] = std::current_exception();
    }
  }
  for (const std::exception_ptr& e : errors) {
    if (e) {
      std::rethrow_exception(e);
    }
  }
  return candidates;
}

// The index of the best candidate; ties keep the earlier one.
std::size_t best_of(const std::vector<Candidate>& candidates) {
  std::size_t best = 0;
  for (std::size_t k = 1; k < candidates.size(); ++k) {
    if (candidates[k].score.better_than(candidates[best].score)) {
      best = k;
    }
  }
  return best;
}

// A screen below this many columns would rank the settings by noise.
constexpr Eigen::Index kMinScreenColumns = 1024;

// The search on one precision. A candidate's cost grows with calibration columns x multiply-adds
// (GPTQ's second moments and the layer chain), so where the calibration pass is larger than
// QuantizeOptions::screen_mac_budget affords, every setting is first screened on that many of its
// columns and only the search_finalists best are quantized on the whole pass, the best of those
// winning (the paper's network: 36 candidates on about 1,260 columns, then 3 per precision on
// about 5,000; the small and ACAS Xu networks never screen, their whole pass is affordable).
QuantizedModel quantize_at(const CalibrationPass& pass, const QuantizeOptions& options,
                           mlp::Precision precision, const Validation& validation,
                           QuantizeDiagnostics* diagnostics) {
  std::vector<QuantizeOptions> grid = search_grid(options, precision);
  std::size_t tried = grid.size();
  const Eigen::Index screen =
      affordable_columns(pass.model, options.screen_mac_budget, kMinScreenColumns);
  if (grid.size() > options.search_finalists && screen < pass.calibration.cols()) {
    const std::vector<Candidate> screened =
        quantize_candidates(column_subset(pass, screen), grid, precision, validation);
    std::vector<std::size_t> order(grid.size());
    for (std::size_t k = 0; k < order.size(); ++k) {
      order[k] = k;
    }
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return screened[a].score.better_than(screened[b].score);
    });
    order.resize(options.search_finalists);
    std::sort(order.begin(), order.end());  // grid order, so that ties still keep the earlier
    std::vector<QuantizeOptions> finalists;
    for (const std::size_t k : order) {
      finalists.push_back(grid[k]);
    }
    grid = std::move(finalists);
    tried += grid.size();
  }
  std::vector<Candidate> candidates = quantize_candidates(pass, grid, precision, validation);
  Candidate& best = candidates[best_of(candidates)];
  best.diagnostics.validation_agreement = best.score.agreement;
  best.diagnostics.validation_samples = validation.size();
  best.diagnostics.candidates = tried;
  best.diagnostics.precision = precision;
  if (diagnostics != nullptr) {
    *diagnostics = std::move(best.diagnostics);
  }
  return std::move(best.model);
}

}  // namespace

const char* to_string(PrecisionChoice choice) {
  switch (choice) {
    case PrecisionChoice::kInt8:
      return "int8";
    case PrecisionChoice::kInt16:
      return "int16";
    case PrecisionChoice::kAuto:
      return "auto";
  }
  return "unknown";
}

const char* to_string(mlp::Precision precision) {
  return precision == mlp::Precision::kInt16 ? "int16" : "int8";
}

QuantizedModel quantize(const FloatMlp& model, const Eigen::MatrixXf& full_calibration,
                        const QuantizeOptions& options, QuantizeDiagnostics* diagnostics) {
  check_capacity(model, full_calibration);
  // The candidates are the parallelism (quantize_candidates), and the float products outside
  // them on one thread keep the network chosen the same whatever the thread count.
  const SingleThreadedEigen single_threaded;
  // Every candidate passes the calibration set through GPTQ and the layer chain, so a large
  // network calibrates on evenly spaced columns, as many as search_mac_budget affords and never
  // fewer than 4,096 (the paper's network: about 5,000 of its ~12,000 in-flight observations;
  // the small and ACAS Xu networks: all).
  const Eigen::Index keep = affordable_columns(model, options.search_mac_budget, 4096);
  const CalibrationPass pass =
      calibration_pass(model,
                       keep < full_calibration.cols()
                           ? Eigen::MatrixXf(full_calibration(
                                 Eigen::all, evenly_spaced(full_calibration.cols(), keep)))
                           : full_calibration,
                       options);
  const Validation validation(model, options);
  if (options.precision != PrecisionChoice::kAuto) {
    const mlp::Precision precision = options.precision == PrecisionChoice::kInt16
                                         ? mlp::Precision::kInt16
                                         : mlp::Precision::kInt8;
    return quantize_at(pass, options, precision, validation, diagnostics);
  }
  // kAuto: int8 where it reaches the agreement asked for, else int16 (unless int8 is better).
  QuantizeDiagnostics d8;
  QuantizedModel q8 = quantize_at(pass, options, mlp::Precision::kInt8, validation, &d8);
  if (d8.validation_agreement >= options.auto_int8_agreement) {
    d8.int8_validation_agreement = d8.validation_agreement;
    if (diagnostics != nullptr) {
      *diagnostics = std::move(d8);
    }
    return q8;
  }
  QuantizeDiagnostics d16;
  QuantizedModel q16 = quantize_at(pass, options, mlp::Precision::kInt16, validation, &d16);
  const bool keep_int8 = d8.validation_agreement >= d16.validation_agreement;
  QuantizeDiagnostics& chosen = keep_int8 ? d8 : d16;
  chosen.int8_validation_agreement = d8.validation_agreement;
  chosen.candidates = d8.candidates + d16.candidates;
  if (diagnostics != nullptr) {
    *diagnostics = std::move(chosen);
  }
  return keep_int8 ? std::move(q8) : std::move(q16);
}

}  // namespace acas::offline
