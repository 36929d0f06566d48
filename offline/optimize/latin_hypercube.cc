#include "offline/optimize/latin_hypercube.h"

#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "offline/common/counter_rng.h"

namespace acas::offline::optimize {

namespace {

Eigen::MatrixXd one_design(Eigen::Index n, Eigen::Index d, CounterRng& rng) {
  Eigen::MatrixXd design(n, d);
  std::vector<Eigen::Index> strata(static_cast<std::size_t>(n));
  for (Eigen::Index k = 0; k < d; ++k) {
    std::iota(strata.begin(), strata.end(), Eigen::Index{0});
    for (std::size_t i = strata.size(); i > 1; --i) {  // Fisher-Yates
      std::swap(strata[i - 1], strata[rng.below(i)]);
    }
    for (Eigen::Index i = 0; i < n; ++i) {
      design(i, k) = (static_cast<double>(strata[static_cast<std::size_t>(i)]) + rng.uniform()) /
                     static_cast<double>(n);
    }
  }
  return design;
}

}  // namespace

double min_pairwise_distance(const Eigen::MatrixXd& points) {
  double best = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    for (Eigen::Index j = i + 1; j < points.rows(); ++j) {
      best = std::min(best, (points.row(i) - points.row(j)).norm());
    }
  }
  return best;
}

Eigen::MatrixXd latin_hypercube(Eigen::Index n, Eigen::Index d, std::uint64_t seed,
                                int candidates) {
  if (n < 1 || d < 1 || candidates < 1) {
    throw std::invalid_argument("latin hypercube: points (" + std::to_string(n) +
                                "), dimensions (" + std::to_string(d) + ") and candidates (" +
                                std::to_string(candidates) + ") must all be at least 1");
  }
  Eigen::MatrixXd best;
  double best_spread = -1.0;
  for (int c = 0; c < candidates; ++c) {
    CounterRng rng(seed, static_cast<std::uint64_t>(c));
    Eigen::MatrixXd design = one_design(n, d, rng);
    const double spread = candidates > 1 ? min_pairwise_distance(design) : 0.0;
    if (spread > best_spread) {
      best_spread = spread;
      best = std::move(design);
    }
  }
  return best;
}

Eigen::MatrixXd latin_hypercube(const SearchSpace& space, Eigen::Index n, std::uint64_t seed,
                                int candidates) {
  validate(space);
  return from_unit(space, latin_hypercube(n, space.dimension(), seed, candidates));
}

}  // namespace acas::offline::optimize
