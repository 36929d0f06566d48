#include "offline/verify/symmetry.h"

#include <stdexcept>
#include <string>
#include <utility>

#include "runtime/core/advisory/actions.h"

namespace acas::offline::verify {
namespace {

// The features the mirror negates: the track frame's y components and the sines.
constexpr obs::Feature kNegated[] = {obs::kRelY, obs::kRelVy, obs::kSinBearing,
                                     obs::kSinRelHeading};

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
  if (model.input_dim() != static_cast<Eigen::Index>(obs::kFeatureCount)) {
    throw std::invalid_argument("the symmetry is a property of a policy over the " +
                                std::to_string(obs::kFeatureCount) +
                                " observation features; this network takes " +
                                std::to_string(model.input_dim()) + " inputs");
  }
  const InputNormalization& n = model.input();
  for (const obs::Feature f : kNegated) {
    if (n.mean(f) != 0.0F || n.lo(f) != -n.hi(f)) {
      throw std::invalid_argument(std::string("the model's normalisation of ") +
                                  obs::kFeatureSpecs[f].name +
                                  " is not symmetric about 0 (mean 0, lo = -hi), so the mirrored "
                                  "observation is no mirror of the network's input; the symmetry "
                                  "cannot be decided for this model");
    }
  }
  if (n.mean(obs::kPrevLeft) != n.mean(obs::kPrevRight) ||
      n.range(obs::kPrevLeft) != n.range(obs::kPrevRight) ||
      n.lo(obs::kPrevLeft) != n.lo(obs::kPrevRight) ||
      n.hi(obs::kPrevLeft) != n.hi(obs::kPrevRight)) {
    throw std::invalid_argument(
        "the model normalises prev_left and prev_right differently, so swapping them is no "
        "mirror of the network's input; the symmetry cannot be decided for this model");
  }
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
      Eigen::MatrixXf mirrored = d.weights;
      for (const obs::Feature f : kNegated) {
        mirrored.col(f) = -mirrored.col(f);
      }
      mirrored.col(obs::kPrevLeft).swap(mirrored.col(obs::kPrevRight));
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

std::vector<Conjunction> asymmetry(const FloatMlp& model) {
  const Eigen::Index k = model.output_dim();
  if (k != advisory::kActionCount) {
    throw std::invalid_argument(
        "the symmetry speaks of the " + std::to_string(advisory::kActionCount) +
        " advisories; this network gives " + std::to_string(k) + " outputs");
  }
  // Best is the largest under argmax, the smallest under argmin.
  const double sign = model.rule() == mlp::OutputRule::kArgMax ? 1.0 : -1.0;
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
  const std::vector<Conjunction> unsafe = asymmetry(model);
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

}  // namespace acas::offline::verify
