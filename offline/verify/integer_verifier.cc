#include "offline/verify/integer_verifier.h"

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "offline/common/eigen_threads.h"
#include "offline/verify/shared_search.h"

namespace acas::offline::verify {
namespace {

using Clock = std::chrono::steady_clock;

// Floats in the order of their values, as integers, so that a bisection can walk them.
std::int64_t float_key(float f) {
  std::uint32_t bits = 0;
  std::memcpy(&bits, &f, sizeof bits);
  const std::int64_t magnitude = bits & 0x7FFFFFFFU;
  return (bits & 0x80000000U) != 0 ? -magnitude : magnitude;
}

float key_float(std::int64_t key) {
  const std::uint32_t bits =
      key < 0 ? 0x80000000U | static_cast<std::uint32_t>(-key) : static_cast<std::uint32_t>(key);
  float f = 0.0F;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

// The smallest float not below x, the largest not above: the float range inside [a, b].
float float_at_or_above(double x) {
  const auto f = static_cast<float>(x);
  return static_cast<double>(f) < x ? std::nextafter(f, std::numeric_limits<float>::infinity()) : f;
}
float float_at_or_below(double x) {
  const auto f = static_cast<float>(x);
  return static_cast<double>(f) > x ? std::nextafter(f, -std::numeric_limits<float>::infinity())
                                    : f;
}

// A box of at most this many quantized points is split on by its intervals alone: one
// substitution costs about as much as bounding this many boxes by intervals (ACAS Xu, int8).
constexpr double kSubstitutedPoints = 64.0;

class IntegerSearch {
 public:
  IntegerSearch(const mlp::ModelView& view, mlp::Engine& engine, const Property& property,
                const IntegerUnits& units, const VerifyOptions& options)
      : engine_(engine),
        property_(property),
        units_(units),
        options_(options),
        bounds_(view, property.unsafe, units),
        inputs_(bounds_.inputs()),
        outputs_(bounds_.outputs()) {}

  IntegerVerifyResult run() {
    const auto start = Clock::now();
    std::vector<IntBox> roots;
    for (std::size_t r = 0; r < property_.regions.size(); ++r) {
      if (std::optional<IntBox> box = quantized_region(r)) {
        roots.push_back(std::move(*box));
      }
    }
    const bool timed_out = search_shared(
        std::move(roots), options_.threads, deadline_after(options_.timeout_seconds),
        [this](IntBox box, std::vector<IntBox>& parts) { return step(std::move(box), parts); });
    IntegerVerifyResult out = std::move(out_);
    out.result.boxes = boxes_.load();
    out.result.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    if (found_) {
      out.result.verdict = Verdict::kViolated;
    } else if (timed_out) {
      out.result.reason =
          "the time limit of " + std::to_string(options_.timeout_seconds) + " s ran out";
    } else {
      out.result.verdict = Verdict::kHolds;
    }
    return out;
  }

 private:
  // One box: true when it holds a counterexample (recorded); otherwise its halves still to
  // decide, if any.
  bool step(IntBox box, std::vector<IntBox>& parts) {
    ++boxes_;
    if (is_point(box)) {
      return evaluate(box.lo, box.region);
    }
    if (bounds_.refuted_by_intervals(box)) {
      return false;
    }
    std::vector<std::int32_t> centre(inputs_);
    for (std::size_t i = 0; i < inputs_; ++i) {
      centre[i] = box.lo[i] + (box.hi[i] - box.lo[i]) / 2;
    }
    if (evaluate(centre, box.region)) {
      return true;
    }
    if (points(box) <= kSubstitutedPoints) {
      // The first layer's weights are their own influence: no relaxation cuts a path there.
      const Eigen::RowVectorXd& weights = bounds_.first_layer_weights();
      split(std::move(box), weights, weights.cwiseAbs(), parts);
      return false;
    }
    const IntegerOutcome o = bounds_.refuted(box);
    if (o.safe) {
      return false;
    }
    if (evaluate(corner(o.corner_row, box), box.region)) {
      return true;
    }
    split(std::move(box), o.split_row, o.split_influence, parts);
    return false;
  }

  // The physical float range of region r's input i, inside the region (rounded inward).
  std::pair<float, float> physical_range(std::size_t r, std::size_t i) const {
    const Box& b = property_.regions[r];
    double lo = b.lo(static_cast<Eigen::Index>(i));
    double hi = b.hi(static_cast<Eigen::Index>(i));
    if (units_.input_mean.size() != 0) {
      const auto k = static_cast<Eigen::Index>(i);
      lo = units_.input_mean(k) + units_.input_range(k) * lo;
      hi = units_.input_mean(k) + units_.input_range(k) * hi;
      if (units_.input_range(k) < 0.0) {
        std::swap(lo, hi);
      }
    }
    return {float_at_or_above(lo), float_at_or_below(hi)};
  }

  std::optional<IntBox> quantized_region(std::size_t r) const {
    IntBox box;
    box.region = r;
    for (std::size_t i = 0; i < inputs_; ++i) {
      const auto [lo, hi] = physical_range(r, i);
      if (!(lo <= hi)) {
        return std::nullopt;  // no float input lies in the region
      }
      box.lo.push_back(bounds_.quantize(i, lo));
      box.hi.push_back(bounds_.quantize(i, hi));
    }
    return box;
  }

  bool is_point(const IntBox& box) const { return box.lo == box.hi; }

  double points(const IntBox& box) const {
    double n = 1.0;
    for (std::size_t i = 0; i < inputs_; ++i) {
      n *= static_cast<double>(box.hi[i] - box.lo[i]) + 1.0;
    }
    return n;
  }

  // A float in [lo, hi] that input i quantizes to z, by bisection over the floats in order.
  std::optional<float> preimage(std::size_t i, std::int32_t z, float lo, float hi) const {
    std::int64_t a = float_key(lo);
    std::int64_t b = float_key(hi);
    while (a < b) {  // the first float of [a, b] whose quantized value is at least z
      const std::int64_t mid = a + (b - a) / 2;
      if (bounds_.quantize(i, key_float(mid)) >= z) {
        b = mid;
      } else {
        a = mid + 1;
      }
    }
    const float x = key_float(a);
    return bounds_.quantize(i, x) == z ? std::optional(x) : std::nullopt;
  }

  Eigen::VectorXd property_outputs(const Eigen::VectorXd& q) const {
    if (units_.output_scale.size() == 0) {
      return q;
    }
    return (q - units_.output_offset).cwiseQuotient(units_.output_scale);
  }

  // Runs the engine on an input that quantizes to z in region `region`; true when unsafe.
  bool evaluate(const std::vector<std::int32_t>& z, std::size_t region) {
    std::vector<float> x(inputs_);
    for (std::size_t i = 0; i < inputs_; ++i) {
      const auto [lo, hi] = physical_range(region, i);
      const std::optional<float> found = preimage(i, z[i], lo, hi);
      if (!found) {
        return false;  // no input of the region reaches this point
      }
      x[i] = *found;
    }
    std::vector<float> q(outputs_);
    // One engine (one arena) for every thread.
    std::lock_guard lock(engine_mutex_);
    const mlp::EngineStatus status = engine_.infer(x, 1, q);
    if (status != mlp::EngineStatus::kOk) {
      throw std::runtime_error(std::string("the runtime engine failed: ") + mlp::to_string(status));
    }
    const Eigen::VectorXd y =
        property_outputs(Eigen::Map<const Eigen::VectorXf>(q.data(), outputs_).cast<double>());
    if (unsafe_term(property_, y) < 0) {
      return false;
    }
    if (found_) {
      return true;  // another thread's witness stands
    }
    found_ = true;
    out_.physical_input = Eigen::Map<const Eigen::VectorXf>(x.data(), inputs_);
    out_.quantized_input = Eigen::Map<const Eigen::VectorXi>(z.data(), inputs_);
    Eigen::VectorXd stated = out_.physical_input.cast<double>();
    if (units_.input_mean.size() != 0) {
      stated = (stated - units_.input_mean).cwiseQuotient(units_.input_range);
    }
    out_.result.counterexample = stated.cast<float>();
    out_.result.outputs = y.cast<float>();
    return true;
  }

  // The integer point nearest the corner of the box that minimises f . [z; 1].
  std::vector<std::int32_t> corner(const Eigen::RowVectorXd& f, const IntBox& box) const {
    std::vector<std::int32_t> z(inputs_);
    for (std::size_t i = 0; i < inputs_; ++i) {
      const double fi = f(static_cast<Eigen::Index>(i));
      z[i] = fi > 0.0 ? box.lo[i] : fi < 0.0 ? box.hi[i] : box.lo[i] + (box.hi[i] - box.lo[i]) / 2;
    }
    return z;
  }

  // Halves the box along the input whose width weighs most in the live constraint's bound
  // (split_weight); the search goes on first into the half where that bound dips lower.
  void split(IntBox box, const Eigen::RowVectorXd& row, const Eigen::RowVectorXd& influence,
             std::vector<IntBox>& parts) const {
    std::size_t widest = 0;
    double best = -1.0;
    for (std::size_t i = 0; i < inputs_; ++i) {
      const auto k = static_cast<Eigen::Index>(i);
      const double score =
          split_weight(row(k), influence(k), static_cast<double>(box.hi[i] - box.lo[i]));
      if (box.hi[i] > box.lo[i] && score > best) {
        best = score;
        widest = i;
      }
    }
    IntBox upper = box;
    const std::int32_t mid = box.lo[widest] + (box.hi[widest] - box.lo[widest]) / 2;
    box.hi[widest] = mid;
    upper.lo[widest] = mid + 1;
    if (row(static_cast<Eigen::Index>(widest)) < 0.0) {
      std::swap(box, upper);
    }
    parts.push_back(std::move(upper));
    parts.push_back(std::move(box));
  }

  mlp::Engine& engine_;
  const Property& property_;
  const IntegerUnits& units_;
  const VerifyOptions& options_;
  const IntegerBounds bounds_;
  const std::size_t inputs_;
  const std::size_t outputs_;
  std::mutex engine_mutex_;  // also guards found_ and out_
  std::atomic<std::size_t> boxes_{0};
  bool found_ = false;
  IntegerVerifyResult out_;
};

}  // namespace

IntegerVerifyResult verify_integer(const mlp::ModelView& view, mlp::Engine& engine,
                                   const Property& property, const IntegerUnits& units,
                                   const VerifyOptions& options) {
  if (view.num_layers == 0 || !engine.initialized()) {
    throw std::invalid_argument("verify_integer: no network (the blob is not armed)");
  }
  const Eigen::Index inputs = view.layers[0].inputs;
  const Eigen::Index outputs = view.layers[view.num_layers - 1].outputs;
  if (property.inputs != inputs || property.outputs != outputs) {
    throw std::invalid_argument(property.source + " speaks of " + std::to_string(property.inputs) +
                                " inputs and " + std::to_string(property.outputs) +
                                " outputs; the network has " + std::to_string(inputs) + " and " +
                                std::to_string(outputs));
  }
  const auto per = [](const Eigen::VectorXd& a, const Eigen::VectorXd& b, Eigen::Index n) {
    return a.size() == b.size() && (a.size() == 0 || a.size() == n) && (a.array() != 0.0).all();
  };
  if (!per(units.input_range, units.input_mean, inputs) ||
      !per(units.output_scale, units.output_offset, outputs)) {
    throw std::invalid_argument(
        "verify_integer: the units need a non-zero range and a mean per input, a non-zero scale "
        "and an offset per output");
  }
  // The bounds' small products are quicker on the calling thread than shared out by Eigen.
  const SingleThreadedEigen single_threaded;
  return IntegerSearch(view, engine, property, units, options).run();
}

}  // namespace acas::offline::verify
