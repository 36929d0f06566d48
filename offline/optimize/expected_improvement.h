// Expected improvement for minimization (lower objective is better: the score V is minimized)
// and its maximization over the search space.
//
//   EI = E[max(best - xi - f, 0)], f ~ N(mean, sd^2)
//      = (best - xi - mean) Phi(z) + sd phi(z),  z = (best - xi - mean) / sd
//
// Phi is evaluated as erfc(-z / sqrt2) / 2, which keeps its relative accuracy deep in the lower
// tail where 1 + erf would cancel; at sd = 0 EI is the plain improvement max(best - xi - mean, 0).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <span>

#include "offline/optimize/box_minimizer.h"
#include "offline/optimize/gaussian_process.h"

namespace acas::offline::optimize {

struct ExpectedImprovement {
  double value = 0.0;
  double d_mean = 0.0;  // d EI / d mean = -Phi(z)
  double d_sd = 0.0;    // d EI / d sd = phi(z)
};

ExpectedImprovement expected_improvement(double mean, double sd, double best, double xi = 0.0);

// EI of the surrogate's latent objective at x; its gradient with respect to x when non-null.
double expected_improvement_at(const GaussianProcess& gp, const Eigen::VectorXd& x, double best,
                               double xi, Eigen::VectorXd* gradient);

// An inequality constraint c(x) <= limit on an outcome measured beside the objective, with its own
// surrogate of c (Gardner et al. 2014, "Bayesian optimization with inequality constraints";
// Gelbart, Snoek, Adams 2014). The surrogate must outlive this.
struct ConstraintSurrogate {
  const GaussianProcess* gp = nullptr;
  double limit = 0.0;
};

// P(c(x) <= limit) = Phi((limit - mean) / sd) under the constraint's surrogate (at sd = 0: 1 or
// 0); its gradient with respect to x when non-null.
double probability_of_feasibility(const ConstraintSurrogate& constraint, const Eigen::VectorXd& x,
                                  Eigen::VectorXd* gradient);

// The acquisition a proposal maximizes: EI over `best` times the probability that every
// constraint holds (constrained EI). Without a feasible incumbent (`best` empty) EI has nothing to
// improve on, so the probability of feasibility alone leads the search into the feasible region
// first; that needs at least one constraint (std::invalid_argument). Without constraints it is EI.
double acquisition_at(const GaussianProcess& gp, std::span<const ConstraintSurrogate> constraints,
                      std::optional<double> best, double xi, const Eigen::VectorXd& x,
                      Eigen::VectorXd* gradient);

struct EiMaximizerOptions {
  double xi = 0.0;             // improvement margin; 0 is plain EI
  int candidates = 1000;       // space-filling (LHS) points where EI is evaluated first
  int local_candidates = 250;  // uniform in a box of local_half_width around the best data point
  double local_half_width = 0.05;  // in unit-cube units
  int starts = 8;                  // the best candidates, each refined by the box minimizer
  BoxMinimizerOptions minimizer;
};

// Throws std::invalid_argument naming the field.
void validate(const EiMaximizerOptions& options);

struct EiMaximum {
  Eigen::VectorXd x;
  double value = 0.0;
};

// Multistart maximization of acquisition_at within the space: candidates from CounterRng(seed, 0)
// (space-filling) and (seed, 1) (around the data point `incumbent`, a row of gp.x()), the best
// `starts` of them refined in the unit cube by the projected quasi-Newton method.
EiMaximum maximize_acquisition(const GaussianProcess& gp,
                               std::span<const ConstraintSurrogate> constraints,
                               std::optional<double> best, Eigen::Index incumbent,
                               const EiMaximizerOptions& options, std::uint64_t seed);

// maximize_acquisition of plain EI, around the data point with the smallest value.
EiMaximum maximize_expected_improvement(const GaussianProcess& gp, double best,
                                        const EiMaximizerOptions& options, std::uint64_t seed);

}  // namespace acas::offline::optimize
