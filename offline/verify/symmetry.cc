#include "offline/verify/symmetry.h"

#include <algorithm>
#include <array>
#include <iterator>
#include <mutex>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>

#include "runtime/core/advisory/actions.h"

namespace acas::offline::verify {
namespace {

// The features the mirror negates: the track frame's y components and the sines.
constexpr obs::Feature kNegated[] = {obs::kRelY, obs::kRelVy, obs::kSinBearing,
                                     obs::kSinRelHeading};

// Throws std::invalid_argument unless the normalisation that `of` gives ({lo, hi, mean, range}
// per feature) is symmetric: mean 0 and lo = -hi for the negated features, prev_left's the same as
// prev_right's. Then the mirrored observation's normalised (and quantized) input is the input
// with those features negated and swapped, exactly: negation is exact, and the engine's rounding
// half away from zero and its saturation are symmetric.
template <typename Of>
void check_symmetric(const Of& of) {
  for (const obs::Feature f : kNegated) {
    const std::array<float, 4> n = of(f);
    if (n[2] != 0.0F || n[0] != -n[1]) {
      throw std::invalid_argument(std::string("the model's normalisation of ") +
                                  obs::kFeatureSpecs[f].name +
                                  " is not symmetric about 0 (mean 0, lo = -hi), so the mirrored "
                                  "observation is no mirror of the network's input; the symmetry "
                                  "cannot be decided for this model");
    }
  }
  if (of(obs::kPrevLeft) != of(obs::kPrevRight)) {
    throw std::invalid_argument(
        "the model normalises prev_left and prev_right differently, so swapping them is no "
        "mirror of the network's input; the symmetry cannot be decided for this model");
  }
}

// Where the mirror takes input column i from, and with which sign: the first layer of the
// mirrored copy reads column `from` of the model's, times `sign`.
struct MirroredColumn {
  Eigen::Index from;
  int sign;
};
MirroredColumn mirrored_column(Eigen::Index i) {
  if (i == obs::kPrevLeft || i == obs::kPrevRight) {
    return {i == obs::kPrevLeft ? Eigen::Index{obs::kPrevRight} : Eigen::Index{obs::kPrevLeft}, 1};
  }
  const bool negated = std::find(std::begin(kNegated), std::end(kNegated), i) != std::end(kNegated);
  return {i, negated ? -1 : 1};
}

void require_observation(std::size_t inputs) {
  if (inputs != obs::kFeatureCount) {
    throw std::invalid_argument(
        "the symmetry is a property of a policy over the " + std::to_string(obs::kFeatureCount) +
        " observation features; this network takes " + std::to_string(inputs) + " inputs");
  }
}

// One integer layer of the pair: the first reads the input twice, the second time through the
// mirror; the later ones are block diagonal. Integer weights negate exactly ([-127, 127],
// [-32767, 32767]).
template <typename W>
std::vector<W> pair_weights(const W* w, std::size_t rows, std::size_t cols, bool first) {
  std::vector<W> out(2 * rows * (first ? cols : 2 * cols), W{0});
  const std::size_t stride = first ? cols : 2 * cols;
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t c = 0; c < cols; ++c) {
      out[r * stride + c] = w[r * cols + c];
      if (first) {
        const MirroredColumn m = mirrored_column(static_cast<Eigen::Index>(c));
        out[(rows + r) * stride + c] =
            static_cast<W>(m.sign * w[r * cols + static_cast<std::size_t>(m.from)]);
      } else {
        out[(rows + r) * stride + cols + c] = w[r * cols + c];
      }
    }
  }
  return out;
}

template <typename T>
std::vector<T> twice(const T* v, std::size_t n) {
  std::vector<T> out(v, v + n);
  out.insert(out.end(), v, v + n);
  return out;
}

}  // namespace

State mirror(const State& s) {
  State m = s;
  for (const std::size_t east : {1U, 4U, 7U}) {  // ownship, relative position, intruder
    m[east] = -m[east];
  }
  return m;
}

std::uint8_t mirror_action(std::uint8_t action) {
  const auto h = advisory::horizontal_of(action);
  const advisory::Horizontal swapped =
      h == advisory::Horizontal::kLeft    ? advisory::Horizontal::kRight
      : h == advisory::Horizontal::kRight ? advisory::Horizontal::kLeft
                                          : h;
  return advisory::combine(advisory::vertical_of(action), swapped);
}

advisory::AdvisoryState mirror(const advisory::AdvisoryState& a) {
  return {mirror_action(a.previous_action()), a.alert_seconds(), a.last_vertical_sense(),
          static_cast<std::int8_t>(-a.last_horizontal_sense())};
}

FloatMlp mirrored_pair(const FloatMlp& model) {
  require_observation(static_cast<std::size_t>(model.input_dim()));
  const InputNormalization& n = model.input();
  check_symmetric([&n](obs::Feature f) {
    return std::array<float, 4>{n.lo(f), n.hi(f), n.mean(f), n.range(f)};
  });
  std::vector<DenseLayer> layers;
  for (std::size_t l = 0; l < model.num_layers(); ++l) {
    const DenseLayer& d = model.layers()[l];
    const Eigen::Index rows = d.weights.rows();
    const Eigen::Index cols = d.weights.cols();
    DenseLayer pair;
    pair.bias.resize(2 * rows);
    pair.bias << d.bias, d.bias;
    if (l == 0) {
      // Both copies read the same input; the second through the mirror.
      Eigen::MatrixXf mirrored(rows, cols);
      for (Eigen::Index c = 0; c < cols; ++c) {
        const MirroredColumn m = mirrored_column(c);
        mirrored.col(c) = static_cast<float>(m.sign) * d.weights.col(m.from);
      }
      pair.weights.resize(2 * rows, cols);
      pair.weights << d.weights, mirrored;
    } else {
      pair.weights = Eigen::MatrixXf::Zero(2 * rows, 2 * cols);
      pair.weights.topLeftCorner(rows, cols) = d.weights;
      pair.weights.bottomRightCorner(rows, cols) = d.weights;
    }
    layers.push_back(std::move(pair));
  }
  OutputAffine out;
  out.scale.resize(2 * model.output_dim());
  out.scale << model.output().scale, model.output().scale;
  out.offset.resize(2 * model.output_dim());
  out.offset << model.output().offset, model.output().offset;
  return FloatMlp(std::move(layers), n, std::move(out), model.rule(), model.observation_version());
}

std::vector<Conjunction> asymmetry(mlp::OutputRule rule, Eigen::Index k) {
  if (k != advisory::kActionCount) {
    throw std::invalid_argument(
        "the symmetry speaks of the " + std::to_string(advisory::kActionCount) +
        " advisories; this network gives " + std::to_string(k) + " outputs");
  }
  // Best is the largest under argmax, the smallest under argmin.
  const double sign = rule == mlp::OutputRule::kArgMax ? 1.0 : -1.0;
  std::vector<Conjunction> unsafe;
  for (Eigen::Index a = 0; a < k; ++a) {
    const Eigen::Index m = mirror_action(static_cast<std::uint8_t>(a));
    Conjunction best;
    for (Eigen::Index c = 0; c < k; ++c) {
      if (c != a) {
        LinearConstraint at_most_a{Eigen::VectorXd::Zero(2 * k), 0.0, false};
        at_most_a.coefficients(c) = sign;
        at_most_a.coefficients(a) = -sign;
        best.push_back(std::move(at_most_a));
      }
    }
    for (Eigen::Index b = 0; b < k; ++b) {
      if (b == m) {
        continue;
      }
      Conjunction term = best;
      LinearConstraint rival{Eigen::VectorXd::Zero(2 * k), 0.0, true};
      rival.coefficients(k + m) = sign;
      rival.coefficients(k + b) = -sign;
      term.push_back(std::move(rival));
      unsafe.push_back(std::move(term));
    }
  }
  return unsafe;
}

StateVerifyResult verify_symmetry(const FloatMlp& model, const std::vector<Box>& regions,
                                  const advisory::AdvisoryState& advisory,
                                  const VerifyOptions& options, std::size_t samples) {
  const FloatMlp pair = mirrored_pair(model);
  const advisory::AdvisoryState mirrored = mirror(advisory);
  const std::vector<Conjunction> unsafe = asymmetry(model.rule(), model.output_dim());
  StateSearch search{
      float_state_bounds(pair, unsafe),
      regions,
      advisory,
      unsafe,
      [&](const State& s, Eigen::VectorXf& y) {
        const auto o = observe(s, advisory);
        const auto om = observe(mirror(s), mirrored);
        const Eigen::VectorXf q =
            model.forward_one(Eigen::Map<const Eigen::VectorXf>(o.data(), o.size()));
        const Eigen::VectorXf qm =
            model.forward_one(Eigen::Map<const Eigen::VectorXf>(om.data(), om.size()));
        y.resize(q.size() + qm.size());
        y << q, qm;
        return model.select(qm) != mirror_action(static_cast<std::uint8_t>(model.select(q)));
      },
      samples};
  return search_states(search, options);
}

QuantizedModel mirrored_pair(const mlp::ModelView& view) {
  require_observation(view.num_layers == 0 ? 0 : view.layers[0].inputs);
  const mlp::InputView& in = view.input;
  check_symmetric([&in](obs::Feature f) {
    return std::array<float, 4>{in.lo[f], in.hi[f], in.mean[f], in.range[f]};
  });
  QuantizedModel pair;
  const std::size_t n = obs::kFeatureCount;
  pair.input_lo.assign(in.lo, in.lo + n);
  pair.input_hi.assign(in.hi, in.hi + n);
  pair.input_mean.assign(in.mean, in.mean + n);
  pair.input_range.assign(in.range, in.range + n);
  pair.input_scale = in.scale;
  pair.rule = view.rule;
  pair.precision = view.precision;
  for (std::size_t l = 0; l < view.num_layers; ++l) {
    const mlp::LayerView& v = view.layers[l];
    const bool first = l == 0;
    const bool last = l + 1 == view.num_layers;
    QuantizedLayer q;
    q.inputs = static_cast<std::uint16_t>(first ? v.inputs : 2 * v.inputs);
    q.outputs = static_cast<std::uint16_t>(2 * v.outputs);
    if (view.precision == mlp::Precision::kInt16) {
      q.weights16 = pair_weights(v.weights16, v.outputs, v.inputs, first);
    } else {
      q.weights = pair_weights(v.weights, v.outputs, v.inputs, first);
    }
    q.bias = twice(v.bias, v.outputs);
    if (last) {
      q.out_scale = twice(v.out_scale, v.outputs);
      q.out_offset = twice(v.out_offset, v.outputs);
    } else {
      q.multiplier = twice(v.multiplier, v.outputs);
      q.shift = twice(v.shift, v.outputs);
    }
    pair.layers.push_back(std::move(q));
  }
  return pair;
}

StateVerifyResult verify_symmetry_integer(const mlp::ModelView& view, mlp::Engine& engine,
                                          const std::vector<Box>& regions,
                                          const advisory::AdvisoryState& advisory,
                                          const VerifyOptions& options, std::size_t samples) {
  if (view.num_layers == 0 || !engine.initialized()) {
    throw std::invalid_argument("verify_symmetry_integer: no network (the blob is not armed)");
  }
  const QuantizedModel pair = mirrored_pair(view);
  const mlp::ModelView pair_view = pair.view();
  const std::size_t k = view.layers[view.num_layers - 1].outputs;
  const std::vector<Conjunction> unsafe = asymmetry(view.rule, static_cast<Eigen::Index>(k));
  const advisory::AdvisoryState mirrored = mirror(advisory);
  std::mutex engine_mutex;  // one engine (one arena) for every thread
  StateSearch search{
      integer_state_bounds(pair_view, unsafe),
      regions,
      advisory,
      unsafe,
      [&](const State& s, Eigen::VectorXf& y) {
        const auto o = observe(s, advisory);
        const auto om = observe(mirror(s), mirrored);
        y.resize(static_cast<Eigen::Index>(2 * k));
        const std::span<float> q(y.data(), k);
        const std::span<float> qm(y.data() + k, k);
        {
          const std::lock_guard lock(engine_mutex);
          for (const mlp::EngineStatus status : {engine.infer(o, 1, q), engine.infer(om, 1, qm)}) {
            if (status != mlp::EngineStatus::kOk) {
              throw std::runtime_error(std::string("the runtime engine failed: ") +
                                       mlp::to_string(status));
            }
          }
        }
        return mlp::select_output(qm, view.rule) !=
               mirror_action(static_cast<std::uint8_t>(mlp::select_output(q, view.rule)));
      },
      samples};
  return search_states(search, options);
}

}  // namespace acas::offline::verify
