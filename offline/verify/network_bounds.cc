#include "offline/verify/network_bounds.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace acas::offline::verify {
namespace {

// gamma_n = n u / (1 - n u), Higham's bound of the relative error of an n-term sum of products
// in floating point with unit roundoff u, for every order of summation. u is 8 double
// roundoffs: the bounds' sums, the relaxation slopes and the concretisation each round once
// more than a plain evaluation does (offline/verify/README.md, "Soundness").
double gamma(Eigen::Index n) {
  const double nu = static_cast<double>(n) * std::ldexp(1.0, -50);
  return nu / (1.0 - nu);
}

void relax(Eigen::Ref<Eigen::RowVectorXd> lower, Eigen::Ref<Eigen::RowVectorXd> upper,
           const Box& box, double& post_hi) {
  const Eigen::Index d = lower.size() - 1;
  const double l_min = minimum(lower, box);
  const double l_max = maximum(lower, box);
  const double u_min = minimum(upper, box);
  const double u_max = maximum(upper, box);
  if (u_max <= 0.0) {
    lower.setZero();
    upper.setZero();
    post_hi = 0.0;
    return;
  }
  post_hi = u_max;
  if (u_min < 0.0) {
    // The chord of ReLU over [u_min, u_max] lies above it.
    const double s = u_max / (u_max - u_min);
    upper *= s;
    upper(d) -= s * u_min;
  }
  if (l_max <= 0.0) {
    lower.setZero();
  } else if (l_min < 0.0) {
    // Any slope in [0, 1] through the origin lies below ReLU.
    lower *= l_max / (l_max - l_min);
  }
}

}  // namespace

double minimum(const Eigen::RowVectorXd& f, const Box& box) {
  const Eigen::Index d = f.size() - 1;
  double sum = f(d);
  for (Eigen::Index i = 0; i < d; ++i) {
    sum += f(i) * (f(i) > 0.0 ? box.lo(i) : box.hi(i));
  }
  return sum;
}

double maximum(const Eigen::RowVectorXd& f, const Box& box) {
  const Eigen::Index d = f.size() - 1;
  double sum = f(d);
  for (Eigen::Index i = 0; i < d; ++i) {
    sum += f(i) * (f(i) > 0.0 ? box.hi(i) : box.lo(i));
  }
  return sum;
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
    const Eigen::MatrixXd w = dense.weights.cast<double>();
    layers_.push_back({w.cwiseMax(0.0), w.cwiseMin(0.0), w.cwiseAbs(), dense.bias.cast<double>()});
  }
}

SymbolicOutputs NetworkBounds::propagate(const Box& box) const {
  const Eigen::Index d = inputs_;
  LinearFunctions lower = LinearFunctions::Zero(d, d + 1);
  lower.leftCols(d).setIdentity();
  LinearFunctions upper = lower;
  // |h| of the previous layer's values, and how far rounding may have carried them off.
  Eigen::VectorXd magnitude = box.lo.cwiseAbs().cwiseMax(box.hi.cwiseAbs());
  Eigen::VectorXd error = Eigen::VectorXd::Zero(d);
  for (std::size_t l = 0; l < layers_.size(); ++l) {
    const Layer& layer = layers_[l];
    // Coefficient-wise products: the operands are a few columns wide, and the verifier's own
    // threads already share the cores (Eigen's blocked product would bring OpenMP in).
    LinearFunctions next_lower =
        layer.positive.lazyProduct(lower) + layer.negative.lazyProduct(upper);
    LinearFunctions next_upper =
        layer.positive.lazyProduct(upper) + layer.negative.lazyProduct(lower);
    next_lower.col(d) += layer.bias;
    next_upper.col(d) += layer.bias;
    error = layer.magnitude * error + gamma(layer.magnitude.cols() + 1) *
                                          (layer.magnitude * magnitude + layer.bias.cwiseAbs());
    const bool hidden = l + 1 < layers_.size();
    magnitude.resize(next_lower.rows());
    for (Eigen::Index k = 0; k < next_lower.rows(); ++k) {
      if (hidden) {
        double post_hi = 0.0;
        relax(next_lower.row(k), next_upper.row(k), box, post_hi);
        magnitude(k) = post_hi + error(k);
      } else {
        magnitude(k) = std::max(std::abs(minimum(next_lower.row(k), box)),
                                std::abs(maximum(next_upper.row(k), box)));
      }
    }
    lower = std::move(next_lower);
    upper = std::move(next_upper);
  }
  return {std::move(lower), std::move(upper), std::move(error)};
}

Eigen::RowVectorXd NetworkBounds::lower_of(const SymbolicOutputs& s, const Eigen::VectorXd& c) {
  Eigen::RowVectorXd f = Eigen::RowVectorXd::Zero(s.lower.cols());
  for (Eigen::Index j = 0; j < c.size(); ++j) {
    if (c(j) > 0.0) {
      f += c(j) * s.lower.row(j);
    } else if (c(j) < 0.0) {
      f += c(j) * s.upper.row(j);
    }
  }
  return f;
}

double NetworkBounds::margin(const SymbolicOutputs& s, const Eigen::VectorXd& c) {
  return c.cwiseAbs().dot(s.error);
}

}  // namespace acas::offline::verify
