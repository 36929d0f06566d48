// The Matern 5/2 covariance with one length scale per dimension (ARD):
//   k(a, b) = s2 (1 + sqrt5 r + 5/3 r^2) exp(-sqrt5 r),  r^2 = sum_k ((a_k - b_k) / l_k)^2.
// Twice differentiable, so the surrogate's mean and variance have smooth gradients for the
// expected-improvement search, yet rough enough for objectives measured on trained networks
// (Snoek, Larochelle, Adams 2012 recommend it over the squared exponential for that reason).
//
// Every derivative shares one factor, slope(r) = -(1/r) dk/dr = 5/3 s2 (1 + sqrt5 r) exp(-sqrt5 r),
// finite at r = 0:
//   dk/da_k      = -slope(r) (a_k - b_k) / l_k^2
//   dk/dlog l_k  =  slope(r) ((a_k - b_k) / l_k)^2
#pragma once

#include <Eigen/Core>

namespace acas::offline::optimize {

struct Matern52 {
  Eigen::VectorXd length_scales;
  double signal_variance = 1.0;

  double scaled_distance(const Eigen::VectorXd& a, const Eigen::VectorXd& b) const;
  double value(double r) const;
  double slope(double r) const;
  // The same, elementwise on an array of scaled distances.
  Eigen::ArrayXXd value(const Eigen::ArrayXXd& r) const;
  Eigen::ArrayXXd slope(const Eigen::ArrayXXd& r) const;
  // k(a_i, b_j) for the rows of a and b.
  Eigen::MatrixXd gram(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) const;
};

}  // namespace acas::offline::optimize
