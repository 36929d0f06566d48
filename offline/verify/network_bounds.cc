#include "offline/verify/network_bounds.h"

#include <algorithm>
#include <cmath>

namespace acas::offline::verify {
double rounding_gamma(Eigen::Index n) {
  const double nu = static_cast<double>(n) * std::ldexp(1.0, -50);
  return nu / (1.0 - nu);
}

double split_weight(double slope, double influence, double width) {
  return (std::sqrt(std::abs(slope) * influence) + 1e-9) * width;
}

double minimum(const Eigen::RowVectorXd& f, const Box& box) {
  const Eigen::Index d = f.size() - 1;
  double sum = f(d);
  for (Eigen::Index i = 0; i < d; ++i) {
    sum += f(i) * (f(i) > 0.0 ? box.lo(i) : box.hi(i));
  }
  return sum;
}

double maximum(const Eigen::RowVectorXd& f, const Box& box) {
  return -minimum(-f, box);
}

Eigen::VectorXd minimizing_corner(const Eigen::RowVectorXd& f, const Box& box) {
  const Eigen::Index d = f.size() - 1;
  Eigen::VectorXd x(d);
  for (Eigen::Index i = 0; i < d; ++i) {
    x(i) = f(i) > 0.0 ? box.lo(i) : f(i) < 0.0 ? box.hi(i) : 0.5 * (box.lo(i) + box.hi(i));
  }
  return x;
}

NetworkBounds::NetworkBounds(const FloatMlp& model)
    : inputs_(model.input_dim()), outputs_(model.output_dim()) {
  for (const DenseLayer& dense : model.layers()) {
    add(dense.weights.cast<double>(), dense.bias.cast<double>());
  }
}

NetworkBounds::NetworkBounds(const std::vector<AffineLayer>& layers)
    : inputs_(layers.front().weights.cols()), outputs_(layers.back().weights.rows()) {
  for (const AffineLayer& layer : layers) {
    add(layer.weights, layer.bias);
  }
}

void NetworkBounds::add(Eigen::MatrixXd weights, Eigen::VectorXd bias) {
  widest_ = std::max(widest_, weights.cols());
  Eigen::MatrixXd magnitude = weights.cwiseAbs();
  layers_.push_back({std::move(weights), std::move(magnitude), std::move(bias)});
}

LinearLowerBounds NetworkBounds::substitute(Eigen::MatrixXd a, std::size_t k, bool lower,
                                            const Relaxation& relaxation, const Box& box) const {
  const Eigen::Index rows = a.rows();
  Eigen::VectorXd constant = Eigen::VectorXd::Zero(rows);
  // The magnitudes of every product formed on the way, for the rounding margin.
  Eigen::MatrixXd magnitude = a.cwiseAbs();
  Eigen::VectorXd constant_magnitude = Eigen::VectorXd::Zero(rows);
  for (std::size_t j = k + 1; j-- > 0;) {
    const Layer& layer = layers_[j];
    constant.noalias() += a * layer.bias;
    constant_magnitude.noalias() += magnitude * layer.bias.cwiseAbs();
    a = a * layer.weights;
    magnitude = magnitude * layer.magnitude;
    if (j == 0) {
      break;
    }
    // a now acts on h_{j-1} = ReLU(z_{j-1}): each coefficient takes the side of the relaxation
    // that bounds its term the right way.
    const LayerRelaxation& r = relaxation.layers[j - 1];
    const Eigen::MatrixXd positive = a.cwiseMax(0.0);
    const Eigen::MatrixXd negative = a.cwiseMin(0.0);
    const Eigen::MatrixXd& to_upper = lower ? negative : positive;
    const Eigen::MatrixXd& to_lower = lower ? positive : negative;
    constant.noalias() += to_upper * r.upper_intercept;
    constant.noalias() += to_lower * r.lower_intercept;
    constant_magnitude.noalias() +=
        magnitude * r.lower_intercept.cwiseAbs().cwiseMax(r.upper_intercept.cwiseAbs());
    a = to_lower * r.lower_slope.asDiagonal();
    a.noalias() += to_upper * r.upper_slope.asDiagonal();
    magnitude =
        magnitude * r.lower_slope.cwiseAbs().cwiseMax(r.upper_slope.cwiseAbs()).asDiagonal();
  }
  LinearLowerBounds out;
  out.functions.resize(rows, inputs_ + 1);
  out.functions.leftCols(inputs_) = a;
  out.functions.col(inputs_) = constant;
  const Eigen::VectorXd x_magnitude = box.lo.cwiseAbs().cwiseMax(box.hi.cwiseAbs());
  out.margin = rounding_gamma(widest_ + 2) * static_cast<double>(k + 2) *
               (magnitude * x_magnitude + constant_magnitude + constant.cwiseAbs());
  out.influence = std::move(magnitude);
  return out;
}

Relaxation NetworkBounds::relax(const Box& box) const {
  return relax(box, [](std::size_t, const Eigen::VectorXd& l, const Eigen::VectorXd& u) {
    const Eigen::Index n = l.size();
    LayerRelaxation r{Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n),
                      Eigen::VectorXd::Zero(n)};
    for (Eigen::Index i = 0; i < n; ++i) {
      if (u(i) <= 0.0) {
        continue;
      }
      if (l(i) >= 0.0) {
        r.lower_slope(i) = r.upper_slope(i) = 1.0;
        continue;
      }
      r.upper_slope(i) = u(i) / (u(i) - l(i));
      r.upper_intercept(i) = -r.upper_slope(i) * l(i);
      // Any slope in [0, 1] bounds ReLU from below; the one of smaller area.
      r.lower_slope(i) = u(i) > -l(i) ? 1.0 : 0.0;
    }
    return r;
  });
}

Relaxation NetworkBounds::relax(const Box& box, const Activation& activation) const {
  Relaxation r;
  for (std::size_t k = 0; k + 1 < layers_.size(); ++k) {
    const Eigen::Index n = layers_[k].weights.rows();
    const Eigen::MatrixXd identity = Eigen::MatrixXd::Identity(n, n);
    const LinearLowerBounds below = substitute(identity, k, true, r, box);
    const LinearLowerBounds above = substitute(identity, k, false, r, box);
    Eigen::VectorXd l(n), u(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      l(i) = minimum(below.functions.row(i), box) - below.margin(i);
      u(i) = maximum(above.functions.row(i), box) + above.margin(i);
    }
    r.layers.push_back(activation(k, l, u));
  }
  return r;
}

LinearLowerBounds NetworkBounds::lower_bounds(const Relaxation& relaxation, const Box& box,
                                              const Eigen::MatrixXd& c) const {
  return substitute(c, layers_.size() - 1, true, relaxation, box);
}

}  // namespace acas::offline::verify
