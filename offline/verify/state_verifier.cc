#include "offline/verify/state_verifier.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <mutex>
#include <random>
#include <span>
#include <stdexcept>
#include <utility>

#include "offline/common/eigen_threads.h"
#include "offline/verify/integer_bounds.h"
#include "offline/verify/network_bounds.h"
#include "offline/verify/refutation.h"
#include "offline/verify/shared_search.h"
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
    const double gain =
        whole - weighed(search.bounds.network_box(observation_bounds(held, search.advisory)));
    const double full = region.hi(i) - region.lo(i);
    const double score = gain + 1e-12 * (box.hi(i) - box.lo(i)) / (full > 0.0 ? full : 1.0);
    if (score > best) {
      best = score;
      split = i;
    }
  }
  return split;
}

// How far y stays from the unsafe set: the least, over its conjunctions, of the most that one of
// their constraints is exceeded by (<= 0 inside, up to strictness).
double excess(const std::vector<Conjunction>& unsafe, const Eigen::VectorXd& y) {
  double least = std::numeric_limits<double>::infinity();
  for (const Conjunction& term : unsafe) {
    double most = -std::numeric_limits<double>::infinity();
    for (const LinearConstraint& c : term) {
      most = std::max(most, c.coefficients.dot(y) - c.bound);
    }
    least = std::min(least, most);
  }
  return least;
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
  const auto deadline = deadline_after(options.timeout_seconds);
  struct Pending {
    Box box;
    bool centre_tried = false;
  };
  std::vector<Pending> roots;
  for (auto region = search.regions.rbegin(); region != search.regions.rend(); ++region) {
    roots.push_back({*region, false});
  }
  struct Candidate {
    State state;
    Eigen::VectorXf outputs;
    bool violates = false;
    double excess = 0.0;
  };
  const auto try_centre = [&](const Box& box) {
    Candidate c{centre_of(box), {}, false, 0.0};
    c.violates = search.violates(c.state, c.outputs);
    c.excess = excess(search.unsafe, c.outputs.cast<double>());
    return c;
  };
  StateVerifyResult out;
  VerifyResult& r = out.result;
  std::mutex found_mutex;
  const auto found = [&](const State& s, Eigen::VectorXf y) {
    std::lock_guard lock(found_mutex);
    if (r.verdict == Verdict::kViolated) {
      return;  // another thread's witness stands
    }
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
  std::atomic<bool> narrow{false};
  std::atomic<std::size_t> boxes{0};
  const auto step = [&](Pending p, std::vector<Pending>& parts) {
    ++boxes;
    const Box features = observation_bounds(p.box, search.advisory);
    const Box network_box = search.bounds.network_box(features);
    const Refutation ref = search.bounds.refute(network_box);
    if (ref.safe) {
      return false;
    }
    if (!p.centre_tried) {
      const Candidate c = try_centre(p.box);
      if (c.violates) {
        found(c.state, c.outputs);
        return true;
      }
    }
    const Eigen::Index split = split_variable(p.box, network_box, ref.live_row, search);
    if (split < 0) {
      narrow = true;
      return false;
    }
    Pending lower{p.box, true};
    Pending upper{std::move(p.box), true};
    const double mid = 0.5 * (lower.box.lo(split) + lower.box.hi(split));
    lower.box.hi(split) = mid;
    upper.box.lo(split) = mid;
    const Candidate a = try_centre(lower.box);
    const Candidate b = a.violates ? a : try_centre(upper.box);
    if (b.violates) {
      found(b.state, b.outputs);
      return true;
    }
    // Depth first into the half whose centre comes nearer the unsafe set: where the quantized
    // observation's corners are unreachable, bisection alone would descend to the float
    // resolution near every quantization step before it meets a counterexample.
    const bool lower_first = a.excess <= b.excess;
    parts.push_back(std::move(lower_first ? upper : lower));
    parts.push_back(std::move(lower_first ? lower : upper));
    return false;
  };
  if (r.verdict != Verdict::kViolated) {
    // The search's own threads share the cores.
    const SingleThreadedEigen single_threaded;
    const bool timed_out = search_shared(std::move(roots), options.threads, deadline, step);
    if (timed_out && r.verdict != Verdict::kViolated) {
      r.reason = "the time limit of " + std::to_string(options.timeout_seconds) + " s ran out";
    }
  }
  r.boxes = boxes.load();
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

StateBounds float_state_bounds(const FloatMlp& network, const std::vector<Conjunction>& unsafe) {
  const auto bounds = std::make_shared<const NetworkBounds>(network);
  auto raw = std::make_shared<const std::vector<Conjunction>>(to_raw_outputs(unsafe, network));
  auto rows = std::make_shared<const Eigen::MatrixXd>(constraint_rows(*raw, network.output_dim()));
  return {
      [input = network.input()](const Box& features) { return normalized_bounds(features, input); },
      [bounds, raw, rows](const Box& box) { return refute(*bounds, *rows, *raw, box); }};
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
  StateSearch search{float_state_bounds(model, property.unsafe),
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

StateBounds integer_state_bounds(const mlp::ModelView& view,
                                 const std::vector<Conjunction>& unsafe) {
  // The engine's outputs are the reported ones: the property's units are the engine's own.
  const auto bounds = std::make_shared<const IntegerBounds>(view, unsafe, IntegerUnits{});
  return {[bounds](const Box& features) {
            // Monotone in each feature: the feature box's ends quantize to the ends of its
            // quantized box.
            Box z{Eigen::VectorXd(features.lo.size()), Eigen::VectorXd(features.lo.size())};
            for (Eigen::Index i = 0; i < features.lo.size(); ++i) {
              const auto k = static_cast<std::size_t>(i);
              z.lo(i) = bounds->quantize(k, static_cast<float>(features.lo(i)));
              z.hi(i) = bounds->quantize(k, static_cast<float>(features.hi(i)));
            }
            return z;
          },
          [bounds](const Box& z) {
            IntBox box;
            for (Eigen::Index i = 0; i < z.lo.size(); ++i) {
              box.lo.push_back(static_cast<std::int32_t>(z.lo(i)));
              box.hi.push_back(static_cast<std::int32_t>(z.hi(i)));
            }
            Refutation r;
            if (bounds->refuted_by_intervals(box)) {
              r.safe = true;
              return r;
            }
            const IntegerOutcome o = bounds->refuted(box);
            r.safe = o.safe;
            r.live_row = o.split_row;
            return r;
          }};
}

StateVerifyResult verify_state_integer(const mlp::ModelView& view, mlp::Engine& engine,
                                       const StateProperty& property, const VerifyOptions& options,
                                       std::size_t samples) {
  if (view.num_layers == 0 || !engine.initialized()) {
    throw std::invalid_argument("verify_state_integer: no network (the blob is not armed)");
  }
  const std::size_t inputs = view.layers[0].inputs;
  const std::size_t outputs = view.layers[view.num_layers - 1].outputs;
  if (inputs != obs::kFeatureCount || property.outputs != static_cast<Eigen::Index>(outputs)) {
    throw std::invalid_argument(property.source + " speaks of the " +
                                std::to_string(obs::kFeatureCount) + " observation features and " +
                                std::to_string(property.outputs) +
                                " outputs; the blob's network takes " + std::to_string(inputs) +
                                " inputs and gives " + std::to_string(outputs));
  }
  std::mutex engine_mutex;  // one engine (one arena) for every thread
  Property stated;
  stated.unsafe = property.unsafe;
  StateSearch search{integer_state_bounds(view, property.unsafe),
                     property.regions,
                     property.advisory,
                     property.unsafe,
                     [&](const State& s, Eigen::VectorXf& y) {
                       const auto o = observe(s, property.advisory);
                       y.resize(static_cast<Eigen::Index>(outputs));
                       const std::lock_guard lock(engine_mutex);
                       const mlp::EngineStatus status =
                           engine.infer(o, 1, std::span<float>(y.data(), outputs));
                       if (status != mlp::EngineStatus::kOk) {
                         throw std::runtime_error(std::string("the runtime engine failed: ") +
                                                  mlp::to_string(status));
                       }
                       return unsafe_term(stated, y.cast<double>()) >= 0;
                     },
                     samples};
  return search_states(search, options);
}

}  // namespace acas::offline::verify
