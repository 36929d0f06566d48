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

namespace {

// erfc keeps Phi's relative accuracy deep in the lower tail, where 1 + erf would cancel.
double standard_normal_cdf(double z) {
  return 0.5 * std::erfc(-z / std::numbers::sqrt2);
}
double standard_normal_pdf(double z) {
  return std::exp(-0.5 * z * z) / std::sqrt(2 * std::numbers::pi);
}

}  // namespace

ExpectedImprovement expected_improvement(double mean, double sd, double best, double xi) {
  const double improvement = best - xi - mean;
  if (!(sd > 0)) {
    return {std::max(improvement, 0.0), improvement > 0 ? -1.0 : 0.0, 0.0};
  }
  const double z = improvement / sd;
  const double cdf = standard_normal_cdf(z);
  const double pdf = standard_normal_pdf(z);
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

double probability_of_feasibility(const ConstraintSurrogate& constraint, const Eigen::VectorXd& x,
                                  Eigen::VectorXd* gradient) {
  const GpPrediction p = constraint.gp->predict(x, gradient != nullptr);
  const double sd = std::sqrt(p.variance);
  if (!(sd > 0)) {
    if (gradient != nullptr) {
      *gradient = Eigen::VectorXd::Zero(x.size());
    }
    return p.mean <= constraint.limit ? 1.0 : 0.0;
  }
  const double z = (constraint.limit - p.mean) / sd;
  if (gradient != nullptr) {
    // dz/dx = -(d mean + z d sd) / sd, with d sd = d variance / (2 sd).
    *gradient =
        -standard_normal_pdf(z) / sd * (p.mean_gradient + z / (2 * sd) * p.variance_gradient);
  }
  return standard_normal_cdf(z);
}

double acquisition_at(const GaussianProcess& gp, std::span<const ConstraintSurrogate> constraints,
                      std::optional<double> best, double xi, const Eigen::VectorXd& x,
                      Eigen::VectorXd* gradient) {
  if (!best && constraints.empty()) {
    throw std::invalid_argument(
        "acquisition: no incumbent and no constraint, so nothing to improve on");
  }
  double value = 1.0;
  if (best) {
    value = expected_improvement_at(gp, x, *best, xi, gradient);
  } else if (gradient != nullptr) {
    *gradient = Eigen::VectorXd::Zero(x.size());
  }
  Eigen::VectorXd feasible_gradient;
  for (const ConstraintSurrogate& c : constraints) {
    const double p =
        probability_of_feasibility(c, x, gradient != nullptr ? &feasible_gradient : nullptr);
    if (gradient != nullptr) {
      *gradient = *gradient * p + value * feasible_gradient;
    }
    value *= p;
  }
  return value;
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

EiMaximum maximize_acquisition(const GaussianProcess& gp,
                               std::span<const ConstraintSurrogate> constraints,
                               std::optional<double> best, Eigen::Index incumbent,
                               const EiMaximizerOptions& options, std::uint64_t seed) {
  validate(options);
  const SearchSpace& space = gp.space();
  const Eigen::Index d = space.dimension();
  const Eigen::VectorXd width = space.upper - space.lower;

  // Candidates in the unit cube: a space-filling design, and a cloud around the incumbent so that
  // a narrow basin already found is refined, not only the wide unexplored regions.
  Eigen::MatrixXd candidates(options.candidates + options.local_candidates, d);
  candidates.topRows(options.candidates) = latin_hypercube(options.candidates, d, seed);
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
    ei[static_cast<std::size_t>(i)] = acquisition_at(
        gp, constraints, best, options.xi, to_space(candidates.row(i).transpose()), nullptr);
  }
  std::vector<std::size_t> order(ei.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  const auto starts = std::min<std::size_t>(static_cast<std::size_t>(options.starts), order.size());
  std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(starts), order.end(),
                    [&](std::size_t a, std::size_t b) { return ei[a] > ei[b]; });

  const BoxObjective negative_ei = [&](const Eigen::VectorXd& u, Eigen::VectorXd& gradient) {
    const double value = acquisition_at(gp, constraints, best, options.xi, to_space(u), &gradient);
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

EiMaximum maximize_expected_improvement(const GaussianProcess& gp, double best,
                                        const EiMaximizerOptions& options, std::uint64_t seed) {
  Eigen::Index incumbent = 0;
  gp.y().minCoeff(&incumbent);
  return maximize_acquisition(gp, {}, best, incumbent, options, seed);
}

}  // namespace acas::offline::optimize
