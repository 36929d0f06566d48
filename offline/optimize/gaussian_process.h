// The surrogate: a Gaussian process with a Matern 5/2 ARD covariance and a noise term, over the
// search space mapped to the unit cube, of the objective standardized to mean 0 and variance 1.
// Both transformations are internal; inputs, predictions and gradients are in the caller's units.
// Hyperparameters (length scales in unit-cube units, signal and noise variance of the
// standardized objective) are fitted by maximizing the log marginal likelihood (Rasmussen and
// Williams 2006, eq. 2.30 and 5.9) with seeded random restarts.
//
// Noise: the tuner's objective is the best of three trained networks, which is itself random, so
// the noise variance is fitted rather than assumed zero; its lower bound keeps noise-free
// benchmark functions well conditioned.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cstdint>
#include <optional>

#include "offline/optimize/box_minimizer.h"
#include "offline/optimize/matern_kernel.h"
#include "offline/optimize/search_space.h"

namespace acas::offline::optimize {

struct GpHyperparameters {
  Eigen::VectorXd length_scales;  // unit-cube units, one per dimension
  double signal_variance = 1.0;   // standardized units
  double noise_variance = 1e-6;   // standardized units
};

// Standardization z = (y - mean) / scale of the objective values.
struct OutputScaling {
  double mean = 0.0;
  double scale = 1.0;
  // Mean and (population) standard deviation; scale 1 if the values do not vary.
  static OutputScaling of(const Eigen::VectorXd& y);
};

struct GpFitOptions {
  double min_length_scale = 0.01;
  double max_length_scale = 10.0;
  double min_signal_variance = 0.01;
  double max_signal_variance = 100.0;
  double min_noise_variance = 1e-8;
  double max_noise_variance = 1.0;
  int restarts = 8;  // random starts besides the fixed default one
  // The likelihood is flat near its optimum (the noise variance especially); digits beyond these
  // change no prediction that matters and cost most of the fit's time.
  BoxMinimizerOptions minimizer{.max_iterations = 100, .value_tolerance = 1e-9};
};

// Throws std::invalid_argument naming the field: a bound not finite and positive, min > max, or
// restarts < 0.
void validate(const GpFitOptions& options);

// Of the latent objective f (noise excluded), in the caller's units.
struct GpPrediction {
  double mean = 0.0;
  double variance = 0.0;
  Eigen::VectorXd mean_gradient;      // d mean / d x; empty unless asked for
  Eigen::VectorXd variance_gradient;  // d variance / d x; empty unless asked for
};

class GaussianProcess {
 public:
  // Conditions on (x rows, y) with the given hyperparameters and output scaling. Throws
  // std::invalid_argument on inconsistent or non-finite data, std::runtime_error if the
  // covariance cannot be factored even with jitter.
  GaussianProcess(SearchSpace space, Eigen::MatrixXd x, Eigen::VectorXd y,
                  GpHyperparameters hyperparameters, OutputScaling scaling);

  // The same hyperparameters and scaling conditioned on other data (e.g. with fantasized values
  // at pending points).
  GaussianProcess conditioned_on(Eigen::MatrixXd x, Eigen::VectorXd y) const;

  GpPrediction predict(const Eigen::VectorXd& x, bool with_gradient = false) const;

  // Of the standardized data under the current hyperparameters.
  double log_marginal_likelihood() const;

  const SearchSpace& space() const { return space_; }
  const Eigen::MatrixXd& x() const { return x_; }
  const Eigen::VectorXd& y() const { return y_; }
  const GpHyperparameters& hyperparameters() const { return hyperparameters_; }
  const OutputScaling& scaling() const { return scaling_; }
  // Jitter added to the standardized covariance's diagonal to factor it (0 when none was needed).
  double jitter() const { return jitter_; }

 private:
  SearchSpace space_;
  Eigen::MatrixXd x_;
  Eigen::VectorXd y_;
  GpHyperparameters hyperparameters_;
  OutputScaling scaling_;
  Matern52 kernel_;
  Eigen::MatrixXd unit_x_;
  Eigen::LLT<Eigen::MatrixXd> factor_;
  Eigen::VectorXd alpha_;  // K^-1 z
  double jitter_ = 0.0;
};

// Standardizes y, maximizes the log marginal likelihood over log-hyperparameters within the
// options' bounds from a default start and options.restarts random ones (restart r from
// CounterRng(seed, r)), and conditions on the data with the best. Throws as the constructor does,
// and std::runtime_error if no start gives a covariance that factors.
GaussianProcess fit_gaussian_process(const SearchSpace& space, const Eigen::MatrixXd& x,
                                     const Eigen::VectorXd& y, const GpFitOptions& options,
                                     std::uint64_t seed);

// Log marginal likelihood of standardized targets z at unit-cube inputs u (rows), with
// theta = (log l_1 .. log l_d, log signal variance, log noise variance), and its gradient with
// respect to theta when gradient is non-null. Returns nullopt if the covariance cannot be factored.
std::optional<double> log_marginal_likelihood(const Eigen::MatrixXd& u, const Eigen::VectorXd& z,
                                              const Eigen::VectorXd& theta,
                                              Eigen::VectorXd* gradient);

}  // namespace acas::offline::optimize
