#include "offline/optimize/expected_improvement.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <stdexcept>
#include <vector>

#include "offline/common/counter_rng.h"
#include "offline/optimize/latin_hypercube.h"

namespace acas::offline::optimize {

ExpectedImprovement expected_improvement(double mean, double sd, double best, double xi) {
  const double improvement = best - xi - mean;
  if (!(sd > 0)) {
    return {std::max(improvement, 0.0), improvement > 0 ? -1.0 : 0.0, 0.0};
  }
  const double z = improvement / sd;
  const double cdf = 0.5 * std::erfc(-z / std::numbers::sqrt2);
  const double pdf = std::exp(-0.5 * z * z) / std::sqrt(2 * std::numbers::pi);
  // The two terms have opposite signs for z < 0; their rounded sum can dip below 0 by an ulp.
  return {std::max(improvement * cdf + sd * pdf, 0.0), -cdf, pdf};
}

double expected_improvement_at(const GaussianProcess& gp, const Eigen::VectorXd& x, double best,
                               double xi, Eigen::VectorXd* gradient) {
  const GpPrediction p = gp.predict(x, gradient != nullptr);
  const double sd = std::sqrt(p.variance);
  const ExpectedImprovement ei = expected_improvement(p.mean, sd, best, xi);
  if (gradient != nullptr) {
    *gradient = ei.d_mean * p.mean_gradient;
    if (sd > 0) {
      *gradient += ei.d_sd / (2 * sd) * p.variance_gradient;
    }
  }
  return ei.value;
}

void validate(const EiMaximizerOptions& o) {
  if (!std::isfinite(o.xi) || o.xi < 0) {
    throw std::invalid_argument("expected improvement: xi must be finite and >= 0");
  }
  if (o.candidates < 1 || o.local_candidates < 0 || o.starts < 1) {
    throw std::invalid_argument(
        "expected improvement: candidates and starts must be >= 1, local_candidates >= 0");
  }
  if (!std::isfinite(o.local_half_width) || !(o.local_half_width > 0)) {
    throw std::invalid_argument("expected improvement: local_half_width must be finite and > 0");
  }
}

EiMaximum maximize_expected_improvement(const GaussianProcess& gp, double best,
                                        const EiMaximizerOptions& options, std::uint64_t seed) {
  validate(options);
  const SearchSpace& space = gp.space();
  const Eigen::Index d = space.dimension();
  const Eigen::VectorXd width = space.upper - space.lower;

  // Candidates in the unit cube: a space-filling design, and a cloud around the best data point
  // so that a narrow basin already found is refined, not only the wide unexplored regions.
  Eigen::MatrixXd candidates(options.candidates + options.local_candidates, d);
  candidates.topRows(options.candidates) = latin_hypercube(options.candidates, d, seed);
  Eigen::Index incumbent = 0;
  gp.y().minCoeff(&incumbent);
  const Eigen::VectorXd center = to_unit(space, gp.x().row(incumbent)).transpose();
  CounterRng rng(seed, 1);
  for (int i = 0; i < options.local_candidates; ++i) {
    for (Eigen::Index k = 0; k < d; ++k) {
      candidates(options.candidates + i, k) = std::clamp(
          center[k] + rng.uniform(-options.local_half_width, options.local_half_width), 0.0, 1.0);
    }
  }

  const auto to_space = [&](const Eigen::VectorXd& u) -> Eigen::VectorXd {
    return space.lower + u.cwiseProduct(width);
  };
  std::vector<double> ei(static_cast<std::size_t>(candidates.rows()));
  for (Eigen::Index i = 0; i < candidates.rows(); ++i) {
    ei[static_cast<std::size_t>(i)] = expected_improvement_at(
        gp, to_space(candidates.row(i).transpose()), best, options.xi, nullptr);
  }
  std::vector<std::size_t> order(ei.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  const auto starts = std::min<std::size_t>(static_cast<std::size_t>(options.starts), order.size());
  std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(starts), order.end(),
                    [&](std::size_t a, std::size_t b) { return ei[a] > ei[b]; });

  const BoxObjective negative_ei = [&](const Eigen::VectorXd& u, Eigen::VectorXd& gradient) {
    const double value = expected_improvement_at(gp, to_space(u), best, options.xi, &gradient);
    gradient = -gradient.cwiseProduct(width);
    return -value;
  };
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(d);
  const Eigen::VectorXd one = Eigen::VectorXd::Ones(d);
  EiMaximum result{to_space(candidates.row(static_cast<Eigen::Index>(order[0])).transpose()),
                   ei[order[0]]};
  for (std::size_t s = 0; s < starts; ++s) {
    const BoxMinimum m = minimize_in_box(
        negative_ei, candidates.row(static_cast<Eigen::Index>(order[s])).transpose(), zero, one,
        options.minimizer);
    if (-m.value > result.value) {
      result = {to_space(m.x), -m.value};
    }
  }
  return result;
}

}  // namespace acas::offline::optimize
