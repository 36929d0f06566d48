#include "offline/verify/integer_verifier.h"

#include <algorithm>
#include <array>
#include <cfloat>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "runtime/core/mlp/requantize.h"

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

struct IntBox {
  std::vector<std::int32_t> lo, hi;
  std::size_t region = 0;
};

class IntegerSearch {
 public:
  IntegerSearch(const mlp::ModelView& view, mlp::Engine& engine, const Property& property,
                const IntegerUnits& units, const VerifyOptions& options)
      : view_(view), engine_(engine), property_(property), units_(units), options_(options) {
    const mlp::LayerView& first = view_.layers[0];
    inputs_ = first.inputs;
    outputs_ = view_.layers[view_.num_layers - 1].outputs;
    weight_of_input_.assign(inputs_, 1.0);
    for (std::size_t o = 0; o < first.outputs; ++o) {
      for (std::size_t i = 0; i < inputs_; ++i) {
        weight_of_input_[i] += std::abs(static_cast<double>(weight(first, o, i)));
      }
    }
  }

  IntegerVerifyResult run() {
    const auto start = Clock::now();
    const Clock::time_point deadline =
        options_.timeout_seconds > 0.0
            ? start + std::chrono::duration_cast<Clock::duration>(
                          std::chrono::duration<double>(options_.timeout_seconds))
            : Clock::time_point::max();
    std::vector<IntBox> pending;
    for (std::size_t r = 0; r < property_.regions.size(); ++r) {
      if (std::optional<IntBox> box = quantized_region(r)) {
        pending.push_back(std::move(*box));
      }
    }
    bool timed_out = false;
    while (!pending.empty() && !found_) {
      if ((boxes_ % 64) == 0 && Clock::now() > deadline) {
        timed_out = true;
        break;
      }
      IntBox box = std::move(pending.back());
      pending.pop_back();
      ++boxes_;
      if (is_point(box)) {
        evaluate(box.lo, box.region);
        continue;
      }
      if (refuted(box)) {
        continue;
      }
      std::vector<std::int32_t> centre(inputs_);
      for (std::size_t i = 0; i < inputs_; ++i) {
        centre[i] = box.lo[i] + (box.hi[i] - box.lo[i]) / 2;
      }
      if (evaluate(centre, box.region)) {
        break;
      }
      split(std::move(box), pending);
    }
    IntegerVerifyResult out = std::move(out_);
    out.result.boxes = boxes_;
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
  std::int32_t weight(const mlp::LayerView& layer, std::size_t o, std::size_t i) const {
    const std::size_t k = o * layer.inputs + i;
    return view_.precision == mlp::Precision::kInt16 ? layer.weights16[k] : layer.weights[k];
  }

  std::int32_t quantize(std::size_t i, float x) const {
    const mlp::InputView& in = view_.input;
    return view_.precision == mlp::Precision::kInt16
               ? mlp::quantize_input16(x, in.lo[i], in.hi[i], in.mean[i], in.range[i], in.scale)
               : mlp::quantize_input(x, in.lo[i], in.hi[i], in.mean[i], in.range[i], in.scale);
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
      box.lo.push_back(quantize(i, lo));
      box.hi.push_back(quantize(i, hi));
    }
    return box;
  }

  bool is_point(const IntBox& box) const { return box.lo == box.hi; }

  // A float in [lo, hi] that input i quantizes to z, by bisection over the floats in order.
  std::optional<float> preimage(std::size_t i, std::int32_t z, float lo, float hi) const {
    std::int64_t a = float_key(lo);
    std::int64_t b = float_key(hi);
    while (a < b) {  // the first float of [a, b] whose quantized value is at least z
      const std::int64_t mid = a + (b - a) / 2;
      if (quantize(i, key_float(mid)) >= z) {
        b = mid;
      } else {
        a = mid + 1;
      }
    }
    const float x = key_float(a);
    return quantize(i, x) == z ? std::optional(x) : std::nullopt;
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
    const mlp::EngineStatus status = engine_.infer(x, 1, q);
    if (status != mlp::EngineStatus::kOk) {
      throw std::runtime_error(std::string("the runtime engine failed: ") + mlp::to_string(status));
    }
    const Eigen::VectorXd y =
        property_outputs(Eigen::Map<const Eigen::VectorXf>(q.data(), outputs_).cast<double>());
    if (unsafe_term(property_, y) < 0) {
      return false;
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

  // What the bounds of a box know: each output's interval, and the intervals of the output
  // layer's inputs and accumulators, through which a constraint is bounded as one linear form.
  struct Bounds {
    Eigen::VectorXd ylo, yhi;
    std::vector<std::int64_t> last_lo, last_hi;  // the output layer's inputs
    std::vector<std::int64_t> acc_lo, acc_hi;    // its accumulators
  };

  // Interval bounds over the box, in the engine's integers.
  Bounds bound(const IntBox& box) const {
    Bounds out;
    std::vector<std::int64_t> lo(box.lo.begin(), box.lo.end());
    std::vector<std::int64_t> hi(box.hi.begin(), box.hi.end());
    out.ylo.resize(outputs_);
    out.yhi.resize(outputs_);
    out.acc_lo.resize(outputs_);
    out.acc_hi.resize(outputs_);
    for (std::size_t l = 0; l < view_.num_layers; ++l) {
      const mlp::LayerView& layer = view_.layers[l];
      const bool last = l + 1 == view_.num_layers;
      std::vector<std::int64_t> next_lo(layer.outputs);
      std::vector<std::int64_t> next_hi(layer.outputs);
      for (std::size_t o = 0; o < layer.outputs; ++o) {
        std::int64_t acc_lo = layer.bias[o];
        std::int64_t acc_hi = layer.bias[o];
        for (std::size_t i = 0; i < layer.inputs; ++i) {
          const std::int64_t w = weight(layer, o, i);
          acc_lo += w * (w >= 0 ? lo[i] : hi[i]);
          acc_hi += w * (w >= 0 ? hi[i] : lo[i]);
        }
        if (!last) {
          // Requantization is non-decreasing in the accumulator: its ends bound the row.
          next_lo[o] = requantize(acc_lo, layer, o);
          next_hi[o] = requantize(acc_hi, layer, o);
          continue;
        }
        out.acc_lo[o] = acc_lo;
        out.acc_hi[o] = acc_hi;
        output_interval(acc_lo, acc_hi, layer, o, out.ylo, out.yhi);
      }
      if (last) {
        out.last_lo = std::move(lo);
        out.last_hi = std::move(hi);
        break;
      }
      lo = std::move(next_lo);
      hi = std::move(next_hi);
    }
    return out;
  }

  // The least value of c . Y over the box with the output layer substituted: Y_j = a_j acc_j +
  // b_j + e_j, acc_j = bias_j + sum_i W_ji h_i, so c . Y is one linear form of the layer's inputs
  // h, whose correlations a sum of per-output intervals loses (c = e_0 - e_1 compares two
  // outputs of the same h). e_j is the float rounding of q_j = float(acc_j) * s_j + o_j: three
  // roundings (two with a fused product), at most 4 units of 2^-24 of |acc_j s_j| + |o_j|.
  // `magnitude` collects the terms' sizes for the caller's margin.
  double substituted_least(const LinearConstraint& c, const Bounds& b, double& magnitude) const {
    const mlp::LayerView& layer = view_.layers[view_.num_layers - 1];
    std::vector<double> k(layer.inputs, 0.0);
    double constant = 0.0;
    double rounding = 0.0;
    magnitude = 0.0;
    for (std::size_t j = 0; j < outputs_; ++j) {
      const double cj = c.coefficients(static_cast<Eigen::Index>(j));
      if (cj == 0.0) {
        continue;
      }
      double scale = layer.out_scale[j];
      double offset = layer.out_offset[j];
      if (units_.output_scale.size() != 0) {
        const auto jj = static_cast<Eigen::Index>(j);
        offset = (offset - units_.output_offset(jj)) / units_.output_scale(jj);
        scale /= units_.output_scale(jj);
      }
      const double slope = cj * scale;
      constant += cj * offset + slope * layer.bias[j];
      magnitude += std::abs(cj * offset) + std::abs(slope * layer.bias[j]);
      for (std::size_t i = 0; i < layer.inputs; ++i) {
        k[i] += slope * weight(layer, j, i);
      }
      const double acc =
          static_cast<double>(std::max(std::abs(b.acc_lo[j]), std::abs(b.acc_hi[j])));
      const double q_scale = units_.output_scale.size() != 0
                                 ? std::abs(units_.output_scale(static_cast<Eigen::Index>(j)))
                                 : 1.0;
      rounding += std::abs(cj) * 4.0 * std::ldexp(1.0, -24) *
                  (acc * std::abs(layer.out_scale[j]) + std::abs(layer.out_offset[j])) / q_scale;
      magnitude += std::abs(slope) * acc;
    }
    double least = constant - rounding;
    for (std::size_t i = 0; i < layer.inputs; ++i) {
      const double h = static_cast<double>(k[i] >= 0.0 ? b.last_lo[i] : b.last_hi[i]);
      least += k[i] * h;
      magnitude += std::abs(k[i]) *
                   static_cast<double>(std::max(std::abs(b.last_lo[i]), std::abs(b.last_hi[i])));
    }
    magnitude += rounding;
    return least;
  }

  std::int64_t requantize(std::int64_t acc, const mlp::LayerView& layer, std::size_t o) const {
    // The engine has checked every accumulator fits int32; the clamp only keeps the cast defined.
    const auto a = static_cast<std::int32_t>(std::clamp<std::int64_t>(
        acc, std::numeric_limits<std::int32_t>::min(), std::numeric_limits<std::int32_t>::max()));
    return view_.precision == mlp::Precision::kInt16
               ? mlp::requantize_relu16(a, layer.multiplier[o], layer.shift[o])
               : mlp::requantize_relu(a, layer.multiplier[o], layer.shift[o]);
  }

  // q = float(acc) * scale + offset, the engine's output affine, is monotone in acc; its ends,
  // widened by an ulp against a different contraction of the product, bound q, and Y's affine
  // is widened the same way in double.
  void output_interval(std::int64_t acc_lo, std::int64_t acc_hi, const mlp::LayerView& layer,
                       std::size_t o, Eigen::VectorXd& ylo, Eigen::VectorXd& yhi) const {
    constexpr float kInf = std::numeric_limits<float>::infinity();
    const float a = static_cast<float>(acc_lo) * layer.out_scale[o] + layer.out_offset[o];
    const float b = static_cast<float>(acc_hi) * layer.out_scale[o] + layer.out_offset[o];
    double q_lo = std::nextafter(std::min(a, b), -kInf);
    double q_hi = std::nextafter(std::max(a, b), kInf);
    const auto k = static_cast<Eigen::Index>(o);
    if (units_.output_scale.size() != 0) {
      const double s = units_.output_scale(k);
      const double c = units_.output_offset(k);
      const double u = (q_lo - c) / s;
      const double v = (q_hi - c) / s;
      q_lo = std::nextafter(std::min(u, v), -HUGE_VAL);
      q_hi = std::nextafter(std::max(u, v), HUGE_VAL);
    }
    ylo(k) = q_lo;
    yhi(k) = q_hi;
  }

  // True when every unsafe conjunction has a constraint unmet everywhere in the box.
  bool refuted(const IntBox& box) const {
    const Bounds b = bound(box);
    const auto exceeds = [](const LinearConstraint& c, double least, double margin) {
      return c.strict ? least - margin >= c.bound : least - margin > c.bound;
    };
    // The double sums' own rounding: (terms + 2) units of double precision per magnitude, with
    // a factor 8 for the divisions and products that formed the terms.
    const double terms = static_cast<double>(outputs_ + view_.layers[view_.num_layers - 1].inputs);
    for (const Conjunction& term : property_.unsafe) {
      bool unmet = false;
      for (const LinearConstraint& c : term) {
        double least = 0.0;
        double magnitude = std::abs(c.bound);
        for (Eigen::Index j = 0; j < c.coefficients.size(); ++j) {
          const double cj = c.coefficients(j);
          least += cj * (cj >= 0.0 ? b.ylo(j) : b.yhi(j));
          magnitude += std::abs(cj) * std::max(std::abs(b.ylo(j)), std::abs(b.yhi(j)));
        }
        unmet = unmet || exceeds(c, least, 8.0 * (terms + 2.0) * DBL_EPSILON * magnitude);
        double sub_magnitude = 0.0;
        const double sub_least = substituted_least(c, b, sub_magnitude);
        sub_magnitude += std::abs(c.bound);
        unmet = unmet || exceeds(c, sub_least, 8.0 * (terms + 2.0) * DBL_EPSILON * sub_magnitude);
      }
      if (!unmet) {
        return false;
      }
    }
    return true;
  }

  // Halves the box along the input whose width weighs most in the first layer.
  void split(IntBox box, std::vector<IntBox>& pending) const {
    std::size_t widest = 0;
    double best = -1.0;
    for (std::size_t i = 0; i < inputs_; ++i) {
      const double score = static_cast<double>(box.hi[i] - box.lo[i]) * weight_of_input_[i];
      if (box.hi[i] > box.lo[i] && score > best) {
        best = score;
        widest = i;
      }
    }
    IntBox upper = box;
    const std::int32_t mid = box.lo[widest] + (box.hi[widest] - box.lo[widest]) / 2;
    box.hi[widest] = mid;
    upper.lo[widest] = mid + 1;
    pending.push_back(std::move(upper));
    pending.push_back(std::move(box));
  }

  const mlp::ModelView& view_;
  mlp::Engine& engine_;
  const Property& property_;
  const IntegerUnits& units_;
  const VerifyOptions& options_;
  std::size_t inputs_ = 0;
  std::size_t outputs_ = 0;
  std::vector<double> weight_of_input_;
  std::size_t boxes_ = 0;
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
  return IntegerSearch(view, engine, property, units, options).run();
}

}  // namespace acas::offline::verify
