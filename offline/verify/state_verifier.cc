#include "offline/verify/state_verifier.h"

#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <utility>

#include "offline/verify/network_bounds.h"
#include "offline/verify/refutation.h"
#include "runtime/core/advisory/actions.h"

namespace acas::offline::verify {
namespace {

using Clock = std::chrono::steady_clock;

// X_9 / X_10 of one region, fixed to a whole number in [0, top].
unsigned fixed_value(const Property& stated, const Box& region, Eigen::Index i, unsigned top,
                     const char* what) {
  const double v = region.lo(i);
  if (region.hi(i) != v || v != std::floor(v) || v < 0.0 || v > top) {
    throw std::invalid_argument(stated.source + ": X_" + std::to_string(i) + " (" + what +
                                ") must be fixed to one whole number in [0, " +
                                std::to_string(top) + "], e.g. (assert (>= X_" + std::to_string(i) +
                                " 4)) and (assert (<= X_" + std::to_string(i) + " 4))");
  }
  return static_cast<unsigned>(v);
}

// The network's normalised inputs for every observation of the feature box: the model's
// (clamp(x, lo, hi) - mean) / range, in float, mirrored with outward rounding.
Box normalized_bounds(const Box& features, const InputNormalization& n) {
  Box out{Eigen::VectorXd(features.lo.size()), Eigen::VectorXd(features.lo.size())};
  for (Eigen::Index i = 0; i < features.lo.size(); ++i) {
    const Interval f{static_cast<float>(features.lo(i)), static_cast<float>(features.hi(i))};
    const Interval v = (clamp(f, n.lo(i), n.hi(i)) - Interval{n.mean(i), n.mean(i)}) /
                       Interval{n.range(i), n.range(i)};
    out.lo(i) = v.lo;
    out.hi(i) = v.hi;
  }
  return out;
}

// The float state nearest the middle of the box (within the box's ends rounded outward to
// float, the states observation_bounds covers).
State centre_of(const Box& box) {
  State s{};
  for (std::size_t i = 0; i < kStateCount; ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    s[i] = static_cast<float>(0.5 * (box.lo(k) + box.hi(k)));
  }
  return s;
}

// A box is not split below a few float32 steps of a variable: the states are float32.
bool splittable(double lo, double hi) {
  const double eps = std::numeric_limits<float>::epsilon();
  return hi - lo > 4.0 * eps * std::max({std::abs(lo), std::abs(hi), 1e-30});
}

// The variable whose width weighs most in the live constraint's bound: how much the network
// inputs' widths, weighted by the bound's slopes, shrink when the variable is held at its middle
// (ReluVal's smear, carried through the observation's bounds). A variable moves several features
// at once, so no single feature's slope says which one matters. Ties go to the widest against its
// region. -1 when no variable can be split.
Eigen::Index split_variable(const Box& box, const Box& network_box, const Eigen::RowVectorXd& live,
                            const StateSearch& search) {
  const Eigen::ArrayXd slopes = live.head(network_box.lo.size()).transpose().array().abs();
  const auto weighed = [&](const Box& b) { return (slopes * (b.hi - b.lo).array()).sum(); };
  const double whole = weighed(network_box);
  const Box& region = search.regions.front();
  Eigen::Index split = -1;
  double best = -1.0;
  for (Eigen::Index i = 0; i < box.lo.size(); ++i) {
    if (!splittable(box.lo(i), box.hi(i))) {
      continue;
    }
    Box held = box;
    held.lo(i) = held.hi(i) = 0.5 * (box.lo(i) + box.hi(i));
    const double gain = whole - weighed(normalized_bounds(observation_bounds(held, search.advisory),
                                                          search.network->input()));
    const double full = region.hi(i) - region.lo(i);
    const double score = gain + 1e-12 * (box.hi(i) - box.lo(i)) / (full > 0.0 ? full : 1.0);
    if (score > best) {
      best = score;
      split = i;
    }
  }
  return split;
}

}  // namespace

StateProperty to_state_property(const Property& stated) {
  if (stated.inputs != kStatePropertyInputs) {
    throw std::invalid_argument(stated.source + " declares " + std::to_string(stated.inputs) +
                                " inputs; a state property declares " +
                                std::to_string(kStatePropertyInputs) +
                                " (X_0..X_8 the state, X_9 the previous advisory, X_10 the alert "
                                "seconds; offline/verify/README.md)");
  }
  StateProperty p;
  p.outputs = stated.outputs;
  p.unsafe = stated.unsafe;
  p.source = stated.source;
  for (std::size_t r = 0; r < stated.regions.size(); ++r) {
    const Box& b = stated.regions[r];
    const unsigned previous =
        fixed_value(stated, b, 9, advisory::kActionCount - 1, "the previous advisory");
    const unsigned alert =
        fixed_value(stated, b, 10, advisory::AdvisoryState::kMaxAlertSeconds, "the alert seconds");
    const advisory::AdvisoryState a(static_cast<std::uint8_t>(previous),
                                    static_cast<std::uint16_t>(alert), 0, 0);
    if (r > 0 && (a.previous_action() != p.advisory.previous_action() ||
                  a.alert_seconds() != p.advisory.alert_seconds())) {
      throw std::invalid_argument(stated.source +
                                  ": the input boxes fix different previous advisories or alert "
                                  "times; state one property per advisory state");
    }
    p.advisory = a;
    const auto n = static_cast<Eigen::Index>(kStateCount);
    p.regions.push_back({b.lo.head(n), b.hi.head(n)});
  }
  return p;
}

StateVerifyResult search_states(const StateSearch& search, const VerifyOptions& options) {
  const auto start = Clock::now();
  const FloatMlp& net = *search.network;
  const NetworkBounds bounds(net);
  const std::vector<Conjunction> raw = to_raw_outputs(search.unsafe, net);
  const Eigen::MatrixXd rows = constraint_rows(raw, net.output_dim());
  std::vector<Box> pending(search.regions.rbegin(), search.regions.rend());
  StateVerifyResult out;
  VerifyResult& r = out.result;
  const auto found = [&](const State& s, Eigen::VectorXf y) {
    r.verdict = Verdict::kViolated;
    r.counterexample.resize(kStateCount);
    for (std::size_t i = 0; i < kStateCount; ++i) {
      r.counterexample(static_cast<Eigen::Index>(i)) = s[i];
    }
    r.outputs = std::move(y);
    const auto o = observe(s, search.advisory);
    out.observation = Eigen::Map<const Eigen::VectorXf>(o.data(), obs::kFeatureCount);
  };
  std::mt19937_64 rng(20261222);
  for (std::size_t n = 0; n < search.samples && r.verdict != Verdict::kViolated; ++n) {
    const Box& region = search.regions[n % search.regions.size()];
    State s{};
    for (std::size_t i = 0; i < kStateCount; ++i) {
      const auto k = static_cast<Eigen::Index>(i);
      s[i] = static_cast<float>(
          std::uniform_real_distribution<double>(region.lo(k), region.hi(k))(rng));
    }
    Eigen::VectorXf y;
    if (search.violates(s, y)) {
      found(s, y);
    }
  }
  bool narrow = false;
  while (!pending.empty() && r.verdict != Verdict::kViolated) {
    if (options.timeout_seconds > 0.0 &&
        std::chrono::duration<double>(Clock::now() - start).count() > options.timeout_seconds) {
      r.reason = "the time limit of " + std::to_string(options.timeout_seconds) + " s ran out";
      break;
    }
    Box box = std::move(pending.back());
    pending.pop_back();
    ++r.boxes;
    const Box features = observation_bounds(box, search.advisory);
    const Box network_box = normalized_bounds(features, net.input());
    const Refutation ref = refute(bounds, rows, raw, network_box);
    if (ref.safe) {
      continue;
    }
    const State s = centre_of(box);
    Eigen::VectorXf y;
    if (search.violates(s, y)) {
      found(s, y);
      break;
    }
    const Eigen::Index split = split_variable(box, network_box, ref.live_row, search);
    if (split < 0) {
      narrow = true;
      continue;
    }
    Box other = box;
    const double mid = 0.5 * (box.lo(split) + box.hi(split));
    box.hi(split) = mid;
    other.lo(split) = mid;
    pending.push_back(std::move(other));
    pending.push_back(std::move(box));
  }
  r.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  if (r.verdict != Verdict::kViolated && r.reason.empty()) {
    if (narrow) {
      r.reason =
          "a box reached the float32 resolution of its states undecided (the outputs lie within "
          "the rounding margin of the unsafe set's boundary)";
    } else {
      r.verdict = Verdict::kHolds;
    }
  }
  return out;
}

StateVerifyResult verify_state(const FloatMlp& model, const StateProperty& property,
                               const VerifyOptions& options, std::size_t samples) {
  if (model.input_dim() != static_cast<Eigen::Index>(obs::kFeatureCount) ||
      property.outputs != model.output_dim()) {
    throw std::invalid_argument(property.source + " speaks of the " +
                                std::to_string(obs::kFeatureCount) + " observation features and " +
                                std::to_string(property.outputs) + " outputs; the network takes " +
                                std::to_string(model.input_dim()) + " inputs and gives " +
                                std::to_string(model.output_dim()));
  }
  Property stated;
  stated.unsafe = property.unsafe;
  StateSearch search{&model,
                     property.regions,
                     property.advisory,
                     property.unsafe,
                     [&](const State& s, Eigen::VectorXf& y) {
                       const auto o = observe(s, property.advisory);
                       y = model.forward_one(Eigen::Map<const Eigen::VectorXf>(o.data(), o.size()));
                       return unsafe_term(stated, y.cast<double>()) >= 0;
                     },
                     samples};
  return search_states(search, options);
}

}  // namespace acas::offline::verify
