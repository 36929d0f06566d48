// Small helpers the optimizer tests share.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <initializer_list>
#include <numbers>

#include "offline/common/counter_rng.h"
#include "offline/optimize/proposer.h"
#include "offline/optimize/search_space.h"

namespace acas::offline::optimize {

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

// A box of three costs in [-1, 0], the shape of the reward space the studies search
// (tune::reward_search_space), without the optimizer's tests depending on offline/tune.
inline SearchSpace cost_box() {
  return {{"alert", "reversal", "cease_alert"},
          Eigen::VectorXd::Constant(3, -1.0),
          Eigen::VectorXd::Zero(3)};
}

// Proposer options that keep a proposal to milliseconds: fewer restarts and EI candidates.
inline ProposerOptions quick() {
  ProposerOptions o;
  o.fit.restarts = 2;
  o.ei.candidates = 300;
  o.ei.local_candidates = 50;
  return o;
}

// A standard normal draw (Box-Muller).
inline double normal(CounterRng& rng) {
  const double u = 1.0 - rng.uniform();
  return std::sqrt(-2.0 * std::log(u)) * std::cos(2 * std::numbers::pi * rng.uniform());
}

}  // namespace acas::offline::optimize
