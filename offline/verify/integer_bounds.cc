#include "offline/verify/integer_bounds.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "offline/verify/network_bounds.h"
#include "runtime/core/mlp/engine.h"
#include "runtime/core/mlp/requantize.h"

namespace acas::offline::verify {
namespace {

// Sound linear bounds of a hidden row's requantization h = R(acc) over the integers acc of
// [lo, hi] (offline/verify/README.md, "The integer network"). With k = multiplier / 2^shift and
// M the top activation, g(a) = clamp(k a, 0, M) is a ReLU with a saturation, and
// |R(a) - g(a)| <= 1/2 at every integer a (round half up, then a 1-Lipschitz clamp); so g's
// relaxation, widened by 1/2 and by a relative 2^-40 for its own double rounding, bounds R.
// Where R(lo) = R(hi) the monotone R is that constant.
void relax_requantization(std::int64_t lo, std::int64_t hi, std::int64_t r_lo, std::int64_t r_hi,
                          double k, double top, LayerRelaxation& r, Eigen::Index i) {
  if (r_lo == r_hi) {
    r.lower_slope(i) = r.upper_slope(i) = 0.0;
    r.lower_intercept(i) = r.upper_intercept(i) = static_cast<double>(r_lo);
    return;
  }
  const auto l = static_cast<double>(lo);
  const auto u = static_cast<double>(hi);
  const double knee = top / k;  // where g reaches the top
  const double g_lo = std::clamp(k * l, 0.0, top);
  const double g_hi = std::clamp(k * u, 0.0, top);
  double low = 0.0;
  double low_b = 0.0;
  if (l >= 0.0) {
    // g is concave on [0, inf): its chord lies below it.
    low = (g_hi - g_lo) / (u - l);
    low_b = g_lo - low * l;
  } else if (u > -l) {
    // Through the origin and below both ramps; 0 is the other choice, of smaller area when the
    // box lies mostly below 0.
    low = std::min(k, top / u);
  }
  double up = 0.0;
  double up_b = top;
  if (u <= knee) {
    up = l >= 0.0 ? k : k * u / (u - l);
    up_b = l >= 0.0 ? 0.0 : -up * l;
  } else {
    // Through (min(l, 0), 0) and the knee, or the flat top, whichever is lower at the middle.
    const double foot = std::min(l, 0.0);
    const double slope = top / (knee - foot);
    const double intercept = -slope * foot;
    if (slope * 0.5 * (l + u) + intercept < top) {
      up = slope;
      up_b = intercept;
    }
  }
  const double extent = std::max(std::abs(l), std::abs(u));
  const double noise = 0.5 + std::ldexp(1.0, -40) * (top + (std::max(low, up) + k) * extent +
                                                     std::abs(low_b) + std::abs(up_b));
  r.lower_slope(i) = low;
  r.lower_intercept(i) = low_b - noise;
  r.upper_slope(i) = up;
  r.upper_intercept(i) = up_b + noise;
}

std::vector<AffineLayer> affine_layers(const mlp::ModelView& view) {
  std::vector<AffineLayer> layers;
  for (std::size_t l = 0; l < view.num_layers; ++l) {
    const mlp::LayerView& layer = view.layers[l];
    AffineLayer a{Eigen::MatrixXd(layer.outputs, layer.inputs), Eigen::VectorXd(layer.outputs)};
    for (std::size_t o = 0; o < layer.outputs; ++o) {
      a.bias(static_cast<Eigen::Index>(o)) = layer.bias[o];
      for (std::size_t i = 0; i < layer.inputs; ++i) {
        const std::size_t w = o * layer.inputs + i;
        a.weights(static_cast<Eigen::Index>(o), static_cast<Eigen::Index>(i)) =
            view.precision == mlp::Precision::kInt16 ? layer.weights16[w] : layer.weights[w];
      }
    }
    layers.push_back(std::move(a));
  }
  return layers;
}

}  // namespace

class IntegerBounds::Impl {
 public:
  Impl(const mlp::ModelView& view, std::vector<Conjunction> unsafe, IntegerUnits units)
      : view_(view),
        unsafe_(std::move(unsafe)),
        units_(std::move(units)),
        inputs_(view.layers[0].inputs),
        outputs_(view.layers[view.num_layers - 1].outputs),
        network_(affine_layers(view)) {
    const mlp::LayerView& first = view_.layers[0];
    // Without a substituted bound to split by, the inputs that weigh most in the first layer.
    weight_of_input_ = Eigen::RowVectorXd::Ones(static_cast<Eigen::Index>(inputs_) + 1);
    for (std::size_t o = 0; o < first.outputs; ++o) {
      for (std::size_t i = 0; i < inputs_; ++i) {
        weight_of_input_(static_cast<Eigen::Index>(i)) +=
            std::abs(static_cast<double>(weight(first, o, i)));
      }
    }
  }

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

  // What the bounds of a box know: each output's interval, the intervals of the output layer's
  // inputs and accumulators, and the hidden layers' relaxations, through which a constraint is
  // substituted back to the inputs.
  struct Bounds {
    Box box;  // the integer box as reals
    Eigen::VectorXd ylo, yhi;
    std::vector<std::int64_t> last_lo, last_hi;  // the output layer's inputs
    std::vector<std::int64_t> acc_lo, acc_hi;    // its accumulators
    Relaxation relaxation;
  };

  // The interval of layer's accumulators over inputs in [lo, hi], exact in int64.
  void accumulators(const mlp::LayerView& layer, const std::vector<std::int64_t>& lo,
                    const std::vector<std::int64_t>& hi, std::vector<std::int64_t>& acc_lo,
                    std::vector<std::int64_t>& acc_hi) const {
    acc_lo.resize(layer.outputs);
    acc_hi.resize(layer.outputs);
    for (std::size_t o = 0; o < layer.outputs; ++o) {
      acc_lo[o] = acc_hi[o] = layer.bias[o];
      for (std::size_t i = 0; i < layer.inputs; ++i) {
        const std::int64_t w = weight(layer, o, i);
        acc_lo[o] += w * (w >= 0 ? lo[i] : hi[i]);
        acc_hi[o] += w * (w >= 0 ? hi[i] : lo[i]);
      }
    }
  }

  // Each hidden row's accumulator lies in its interval from the rows below, exact in int64, and
  // (`substituted`) in its back-substituted bounds rounded inward to integers; the requantization
  // of the tighter ends bounds the row's output, and the row is relaxed over them.
  Bounds bound(const IntBox& box, bool substituted) const {
    Bounds out;
    out.box.lo.resize(static_cast<Eigen::Index>(inputs_));
    out.box.hi.resize(static_cast<Eigen::Index>(inputs_));
    for (std::size_t i = 0; i < inputs_; ++i) {
      out.box.lo(static_cast<Eigen::Index>(i)) = box.lo[i];
      out.box.hi(static_cast<Eigen::Index>(i)) = box.hi[i];
    }
    std::vector<std::int64_t> lo(box.lo.begin(), box.lo.end());
    std::vector<std::int64_t> hi(box.hi.begin(), box.hi.end());
    if (!substituted) {
      for (std::size_t k = 0; k + 1 < view_.num_layers; ++k) {
        const mlp::LayerView& layer = view_.layers[k];
        std::vector<std::int64_t> acc_lo;
        std::vector<std::int64_t> acc_hi;
        accumulators(layer, lo, hi, acc_lo, acc_hi);
        lo.resize(layer.outputs);
        hi.resize(layer.outputs);
        for (std::size_t o = 0; o < layer.outputs; ++o) {
          lo[o] = requantize(acc_lo[o], layer, o);
          hi[o] = requantize(acc_hi[o], layer, o);
        }
      }
    }
    const double top =
        view_.precision == mlp::Precision::kInt16 ? mlp::kMaxActivation16 : mlp::kMaxActivation;
    if (substituted) {
      out.relaxation = network_.relax(out.box, [&](std::size_t k, const Eigen::VectorXd& l,
                                                   const Eigen::VectorXd& u) {
        const mlp::LayerView& layer = view_.layers[k];
        std::vector<std::int64_t> acc_lo;
        std::vector<std::int64_t> acc_hi;
        accumulators(layer, lo, hi, acc_lo, acc_hi);
        const auto n = static_cast<Eigen::Index>(layer.outputs);
        LayerRelaxation r{Eigen::VectorXd(n), Eigen::VectorXd(n), Eigen::VectorXd(n),
                          Eigen::VectorXd(n)};
        lo.resize(layer.outputs);
        hi.resize(layer.outputs);
        for (std::size_t o = 0; o < layer.outputs; ++o) {
          const auto row = static_cast<Eigen::Index>(o);
          // Clamped in double first so that the casts stay defined (a NaN bound keeps the
          // interval).
          const auto a = static_cast<std::int64_t>(
              std::ceil(std::max(static_cast<double>(acc_lo[o]), l(row))));
          const auto b = static_cast<std::int64_t>(
              std::floor(std::min(static_cast<double>(acc_hi[o]), u(row))));
          lo[o] = requantize(a, layer, o);
          hi[o] = requantize(b, layer, o);
          relax_requantization(
              a, b, lo[o], hi[o],
              std::ldexp(static_cast<double>(layer.multiplier[o]), -layer.shift[o]), top, r, row);
        }
        return r;
      });
    }
    const mlp::LayerView& last = view_.layers[view_.num_layers - 1];
    accumulators(last, lo, hi, out.acc_lo, out.acc_hi);
    out.ylo.resize(outputs_);
    out.yhi.resize(outputs_);
    for (std::size_t o = 0; o < outputs_; ++o) {
      output_interval(out.acc_lo[o], out.acc_hi[o], last, o, out.ylo, out.yhi);
    }
    out.last_lo = std::move(lo);
    out.last_hi = std::move(hi);
    return out;
  }

  // c . Y as a linear form of the output layer's accumulators: Y_j = a_j acc_j + b_j + e_j, where
  // e_j is the float rounding of q_j = float(acc_j) * s_j + o_j: three roundings (two with a
  // fused product), at most 4 units of 2^-24 of |acc_j s_j| + |o_j|, summed into `rounding`.
  // `magnitude` collects the terms' sizes for the caller's margin.
  struct OutputForm {
    Eigen::RowVectorXd slope;
    double constant = 0.0, rounding = 0.0, magnitude = 0.0;
  };
  OutputForm output_form(const LinearConstraint& c, const Bounds& b) const {
    const mlp::LayerView& layer = view_.layers[view_.num_layers - 1];
    OutputForm f;
    f.slope = Eigen::RowVectorXd::Zero(static_cast<Eigen::Index>(outputs_));
    for (std::size_t j = 0; j < outputs_; ++j) {
      const auto jj = static_cast<Eigen::Index>(j);
      const double cj = c.coefficients(jj);
      if (cj == 0.0) {
        continue;
      }
      double scale = layer.out_scale[j];
      double offset = layer.out_offset[j];
      double q_scale = 1.0;
      if (units_.output_scale.size() != 0) {
        offset = (offset - units_.output_offset(jj)) / units_.output_scale(jj);
        scale /= units_.output_scale(jj);
        q_scale = std::abs(units_.output_scale(jj));
      }
      f.slope(jj) = cj * scale;
      f.constant += cj * offset;
      const double acc =
          static_cast<double>(std::max(std::abs(b.acc_lo[j]), std::abs(b.acc_hi[j])));
      f.rounding += std::abs(cj) * 4.0 * std::ldexp(1.0, -24) *
                    (acc * std::abs(layer.out_scale[j]) + std::abs(layer.out_offset[j])) / q_scale;
      f.magnitude += std::abs(cj * offset) + std::abs(f.slope(jj)) * acc;
    }
    f.magnitude += f.rounding;
    return f;
  }

  // The least value of c . Y over the box with the output layer substituted: c . Y is one linear
  // form of the layer's inputs h, whose correlations a sum of per-output intervals loses
  // (c = e_0 - e_1 compares two outputs of the same h).
  double substituted_least(const OutputForm& f, const Bounds& b, double& magnitude) const {
    const mlp::LayerView& layer = view_.layers[view_.num_layers - 1];
    std::vector<double> k(layer.inputs, 0.0);
    double least = f.constant - f.rounding;
    magnitude = f.magnitude;
    for (std::size_t j = 0; j < outputs_; ++j) {
      const double slope = f.slope(static_cast<Eigen::Index>(j));
      least += slope * layer.bias[j];
      magnitude += std::abs(slope * layer.bias[j]);
      for (std::size_t i = 0; i < layer.inputs; ++i) {
        k[i] += slope * weight(layer, j, i);
      }
    }
    for (std::size_t i = 0; i < layer.inputs; ++i) {
      const double h = static_cast<double>(k[i] >= 0.0 ? b.last_lo[i] : b.last_hi[i]);
      least += k[i] * h;
      magnitude += std::abs(k[i]) *
                   static_cast<double>(std::max(std::abs(b.last_lo[i]), std::abs(b.last_hi[i])));
    }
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

  // The double sums' own rounding: (terms + 2) units of double precision per magnitude, with a
  // factor 8 for the divisions and products that formed the terms.
  double roundoff() const {
    const double terms = static_cast<double>(outputs_ + view_.layers[view_.num_layers - 1].inputs);
    return 8.0 * (terms + 2.0) * DBL_EPSILON;
  }

  static double gap(const LinearConstraint& c, double least, double margin) {
    return least - margin - c.bound;
  }
  static bool exceeds(const LinearConstraint& c, double g) { return c.strict ? g >= 0.0 : g > 0.0; }

  // c unmet over the box by the outputs' intervals, or by the output layer substituted onto its
  // inputs' intervals.
  bool unmet_by_intervals(const LinearConstraint& c, const OutputForm& f, const Bounds& b) const {
    double least = 0.0;
    double magnitude = std::abs(c.bound);
    for (Eigen::Index j = 0; j < c.coefficients.size(); ++j) {
      const double cj = c.coefficients(j);
      least += cj * (cj >= 0.0 ? b.ylo(j) : b.yhi(j));
      magnitude += std::abs(cj) * std::max(std::abs(b.ylo(j)), std::abs(b.yhi(j)));
    }
    if (exceeds(c, gap(c, least, roundoff() * magnitude))) {
      return true;
    }
    double sub_magnitude = 0.0;
    const double sub_least = substituted_least(f, b, sub_magnitude);
    return exceeds(c, gap(c, sub_least, roundoff() * (sub_magnitude + std::abs(c.bound))));
  }

  // Safe by the integer intervals alone: far cheaper than the substitution, and enough for many
  // boxes of a few quantized steps (int8's).
  bool refuted_by_intervals(const IntBox& box) const {
    const Bounds b = bound(box, false);
    for (const Conjunction& term : unsafe_) {
      if (std::none_of(term.begin(), term.end(), [&](const LinearConstraint& c) {
            return unmet_by_intervals(c, output_form(c, b), b);
          })) {
        return false;
      }
    }
    return true;
  }

  // Safe when every unsafe conjunction has a constraint unmet everywhere in the box, by the
  // intervals or by the constraint substituted back through every layer's relaxation to the
  // inputs.
  IntegerOutcome refuted(const IntBox& box) const {
    const Bounds b = bound(box, true);
    std::vector<OutputForm> forms;
    for (const Conjunction& term : unsafe_) {
      for (const LinearConstraint& c : term) {
        forms.push_back(output_form(c, b));
      }
    }
    Eigen::MatrixXd slopes(static_cast<Eigen::Index>(forms.size()),
                           static_cast<Eigen::Index>(outputs_));
    for (std::size_t r = 0; r < forms.size(); ++r) {
      slopes.row(static_cast<Eigen::Index>(r)) = forms[r].slope;
    }
    const LinearLowerBounds deep = network_.lower_bounds(b.relaxation, b.box, slopes);
    IntegerOutcome out;
    double best_gap = -std::numeric_limits<double>::infinity();
    Eigen::Index row = 0;
    for (const Conjunction& term : unsafe_) {
      bool unmet = false;
      double term_gap = -std::numeric_limits<double>::infinity();
      Eigen::RowVectorXd term_row, term_influence;
      Eigen::RowVectorXd sum = Eigen::RowVectorXd::Zero(static_cast<Eigen::Index>(inputs_) + 1);
      for (const LinearConstraint& c : term) {
        const OutputForm& f = forms[static_cast<std::size_t>(row)];
        unmet = unmet || unmet_by_intervals(c, f, b);
        const Eigen::RowVectorXd fn = deep.functions.row(row);
        const double deep_least = minimum(fn, b.box) + f.constant - f.rounding;
        const double deep_gap =
            gap(c, deep_least,
                deep.margin(row) +
                    roundoff() * (f.magnitude + std::abs(deep_least) + std::abs(c.bound)));
        unmet = unmet || exceeds(c, deep_gap);
        sum += fn;
        if (deep_gap > term_gap) {
          term_gap = deep_gap;
          term_row = fn;
          term_influence = deep.influence.row(row);
        }
        ++row;
      }
      if (!unmet && term_gap > best_gap) {
        best_gap = term_gap;
        out.safe = false;
        out.split_row = term_row;
        out.split_influence = term_influence;
        out.corner_row = sum;
      }
    }
    return out;
  }

  const mlp::ModelView& view_;
  const std::vector<Conjunction> unsafe_;
  const IntegerUnits units_;
  const std::size_t inputs_;
  const std::size_t outputs_;
  const NetworkBounds network_;
  Eigen::RowVectorXd weight_of_input_;
};

IntegerBounds::IntegerBounds(const mlp::ModelView& view, std::vector<Conjunction> unsafe,
                             IntegerUnits units)
    : impl_(std::make_unique<const Impl>(view, std::move(unsafe), std::move(units))) {}
IntegerBounds::~IntegerBounds() = default;

std::size_t IntegerBounds::inputs() const {
  return impl_->inputs_;
}
std::size_t IntegerBounds::outputs() const {
  return impl_->outputs_;
}
std::int32_t IntegerBounds::quantize(std::size_t i, float x) const {
  return impl_->quantize(i, x);
}
const Eigen::RowVectorXd& IntegerBounds::first_layer_weights() const {
  return impl_->weight_of_input_;
}
bool IntegerBounds::refuted_by_intervals(const IntBox& box) const {
  return impl_->refuted_by_intervals(box);
}
IntegerOutcome IntegerBounds::refuted(const IntBox& box) const {
  return impl_->refuted(box);
}

}  // namespace acas::offline::verify
