#include "offline/optimize/matern_kernel.h"

#include <cmath>

namespace acas::offline::optimize {

namespace {
const double kSqrt5 = std::sqrt(5.0);
}  // namespace

double Matern52::scaled_distance(const Eigen::VectorXd& a, const Eigen::VectorXd& b) const {
  return (a - b).cwiseQuotient(length_scales).norm();
}

double Matern52::value(double r) const {
  return signal_variance * (1.0 + kSqrt5 * r + 5.0 / 3.0 * r * r) * std::exp(-kSqrt5 * r);
}

double Matern52::slope(double r) const {
  return signal_variance * 5.0 / 3.0 * (1.0 + kSqrt5 * r) * std::exp(-kSqrt5 * r);
}

Eigen::ArrayXXd Matern52::value(const Eigen::ArrayXXd& r) const {
  return signal_variance * (1.0 + kSqrt5 * r + 5.0 / 3.0 * r.square()) * (-kSqrt5 * r).exp();
}

Eigen::ArrayXXd Matern52::slope(const Eigen::ArrayXXd& r) const {
  return signal_variance * 5.0 / 3.0 * (1.0 + kSqrt5 * r) * (-kSqrt5 * r).exp();
}

Eigen::MatrixXd Matern52::gram(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) const {
  const Eigen::RowVectorXd inverse_scale = length_scales.cwiseInverse().transpose();
  Eigen::MatrixXd k(a.rows(), b.rows());
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    for (Eigen::Index j = 0; j < b.rows(); ++j) {
      k(i, j) = value((a.row(i) - b.row(j)).cwiseProduct(inverse_scale).norm());
    }
  }
  return k;
}

}  // namespace acas::offline::optimize
