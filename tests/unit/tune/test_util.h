// Small helpers the tune tests share.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <initializer_list>
#include <numbers>

#include "offline/common/counter_rng.h"

namespace acas::offline::tune {

// A dynamic-size vector from values (fixed-size Eigen vectors converted to VectorXd trip GCC 12's
// array-bounds warning inside the AVX-512 intrinsics under -march=native).
inline Eigen::VectorXd vec(std::initializer_list<double> values) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(values.size()));
  Eigen::Index i = 0;
  for (double x : values) {
    v[i++] = x;
  }
  return v;
}

// A standard normal draw (Box-Muller).
inline double normal(CounterRng& rng) {
  const double u = 1.0 - rng.uniform();
  return std::sqrt(-2.0 * std::log(u)) * std::cos(2 * std::numbers::pi * rng.uniform());
}

}  // namespace acas::offline::tune
