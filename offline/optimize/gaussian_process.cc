#include "offline/optimize/gaussian_process.h"

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "offline/common/counter_rng.h"

namespace acas::offline::optimize {

namespace {

struct CovarianceFactor {
  Eigen::LLT<Eigen::MatrixXd> llt;
  double jitter = 0.0;
};

bool factored(const Eigen::LLT<Eigen::MatrixXd>& llt) {
  if (llt.info() != Eigen::Success) {
    return false;
  }
  const Eigen::VectorXd d = llt.matrixLLT().diagonal();
  return d.allFinite() && (d.array() > 0).all();
}

// Cholesky of k; if that fails (rounding with tiny noise, near-duplicate points), of k plus a
// jitter growing from 1e-10 to 1e-4 of the mean variance, in decades.
std::optional<CovarianceFactor> factor_covariance(const Eigen::MatrixXd& k) {
  CovarianceFactor f{Eigen::LLT<Eigen::MatrixXd>(k), 0.0};
  if (factored(f.llt)) {
    return f;
  }
  const double base = k.diagonal().mean();
  if (!std::isfinite(base) || !(base > 0)) {
    return std::nullopt;
  }
  const Eigen::Index n = k.rows();
  for (double jitter = 1e-10 * base; jitter <= 1e-4 * base * 1.0001; jitter *= 10) {
    f.llt.compute(k + jitter * Eigen::MatrixXd::Identity(n, n));
    if (factored(f.llt)) {
      f.jitter = jitter;
      return f;
    }
  }
  return std::nullopt;
}

Matern52 kernel_of(const Eigen::VectorXd& theta, Eigen::Index d) {
  return {theta.head(d).array().exp().matrix(), std::exp(theta[d])};
}

Eigen::VectorXd theta_of(const GpHyperparameters& h) {
  const Eigen::Index d = h.length_scales.size();
  Eigen::VectorXd theta(d + 2);
  theta << h.length_scales.array().log().matrix(), std::log(h.signal_variance),
      std::log(h.noise_variance);
  return theta;
}

GpHyperparameters hyperparameters_of(const Eigen::VectorXd& theta) {
  const Eigen::Index d = theta.size() - 2;
  return {theta.head(d).array().exp().matrix(), std::exp(theta[d]), std::exp(theta[d + 1])};
}

void check_data(const SearchSpace& space, const Eigen::MatrixXd& x, const Eigen::VectorXd& y) {
  if (x.rows() < 1 || x.cols() != space.dimension() || y.size() != x.rows()) {
    throw std::invalid_argument(
        "gaussian process: needs n >= 1 points of " + std::to_string(space.dimension()) +
        " coordinates and n values; has " + std::to_string(x.rows()) + " x " +
        std::to_string(x.cols()) + " points and " + std::to_string(y.size()) + " values");
  }
  if (!x.allFinite() || !y.allFinite()) {
    throw std::invalid_argument("gaussian process: a point or an objective value is not finite");
  }
}

void check_hyperparameters(const GpHyperparameters& h, Eigen::Index d) {
  if (h.length_scales.size() != d || !h.length_scales.allFinite() ||
      !(h.length_scales.array() > 0).all()) {
    throw std::invalid_argument("gaussian process: length_scales must be " + std::to_string(d) +
                                " finite positive values");
  }
  if (!std::isfinite(h.signal_variance) || !(h.signal_variance > 0)) {
    throw std::invalid_argument("gaussian process: signal_variance must be finite and positive");
  }
  if (!std::isfinite(h.noise_variance) || !(h.noise_variance >= 0)) {
    throw std::invalid_argument("gaussian process: noise_variance must be finite and >= 0");
  }
}

void check_range(const char* name, double lo, double hi) {
  if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo > 0) || !(lo <= hi)) {
    throw std::invalid_argument(std::string("gaussian process fit: min_") + name + " and max_" +
                                name + " must be finite, positive and min <= max");
  }
}

// The log marginal likelihood of fixed data as a function of the log-hyperparameters. The
// squared coordinate differences of every pair are computed once, so each evaluation during the
// fit is a handful of array operations and one Cholesky factorization.
class MarginalLikelihood {
 public:
  MarginalLikelihood(const Eigen::MatrixXd& u, const Eigen::VectorXd& z) : z_(z) {
    for (Eigen::Index k = 0; k < u.cols(); ++k) {
      const Eigen::ArrayXXd column = u.col(k).replicate(1, u.rows()).array();
      squared_differences_.push_back((column - column.transpose()).square());
    }
  }

  std::optional<double> operator()(const Eigen::VectorXd& theta, Eigen::VectorXd* gradient) const {
    const auto d = static_cast<Eigen::Index>(squared_differences_.size());
    const Eigen::Index n = z_.size();
    const Matern52 kernel = kernel_of(theta, d);
    const double noise = std::exp(theta[d + 1]);
    Eigen::ArrayXXd r2 = Eigen::ArrayXXd::Zero(n, n);
    for (Eigen::Index k = 0; k < d; ++k) {
      r2 += squared_differences_[static_cast<std::size_t>(k)] /
            (kernel.length_scales[k] * kernel.length_scales[k]);
    }
    const Eigen::ArrayXXd r = r2.sqrt();
    const Eigen::MatrixXd signal = kernel.value(r).matrix();
    const std::optional<CovarianceFactor> f =
        factor_covariance(signal + noise * Eigen::MatrixXd::Identity(n, n));
    if (!f) {
      return std::nullopt;
    }
    const Eigen::VectorXd alpha = f->llt.solve(z_);
    const double log_det = 2.0 * f->llt.matrixLLT().diagonal().array().log().sum();
    const double lml = -0.5 * z_.dot(alpha) - 0.5 * log_det -
                       0.5 * static_cast<double>(n) * std::log(2 * std::numbers::pi);
    if (gradient != nullptr) {
      // d lml / d theta_j = 1/2 tr((alpha alpha' - K^-1) dK/dtheta_j), dK/dtheta_j symmetric.
      const Eigen::ArrayXXd w =
          (alpha * alpha.transpose() - f->llt.solve(Eigen::MatrixXd::Identity(n, n))).array();
      const Eigen::ArrayXXd w_slope = w * kernel.slope(r);
      gradient->resize(d + 2);
      for (Eigen::Index k = 0; k < d; ++k) {
        (*gradient)[k] = 0.5 * (w_slope * squared_differences_[static_cast<std::size_t>(k)]).sum() /
                         (kernel.length_scales[k] * kernel.length_scales[k]);
      }
      (*gradient)[d] = 0.5 * (w * signal.array()).sum();
      (*gradient)[d + 1] = 0.5 * noise * w.matrix().trace();
    }
    return lml;
  }

 private:
  Eigen::VectorXd z_;
  std::vector<Eigen::ArrayXXd> squared_differences_;
};

}  // namespace

OutputScaling OutputScaling::of(const Eigen::VectorXd& y) {
  OutputScaling s;
  if (y.size() == 0) {
    return s;
  }
  s.mean = y.mean();
  const double sd = std::sqrt((y.array() - s.mean).square().mean());
  s.scale = std::isfinite(sd) && sd > 0 ? sd : 1.0;
  return s;
}

void validate(const GpFitOptions& o) {
  check_range("length_scale", o.min_length_scale, o.max_length_scale);
  check_range("signal_variance", o.min_signal_variance, o.max_signal_variance);
  check_range("noise_variance", o.min_noise_variance, o.max_noise_variance);
  if (o.restarts < 0) {
    throw std::invalid_argument("gaussian process fit: restarts must be >= 0");
  }
}

std::optional<double> log_marginal_likelihood(const Eigen::MatrixXd& u, const Eigen::VectorXd& z,
                                              const Eigen::VectorXd& theta,
                                              Eigen::VectorXd* gradient) {
  return MarginalLikelihood(u, z)(theta, gradient);
}

GaussianProcess::GaussianProcess(SearchSpace space, Eigen::MatrixXd x, Eigen::VectorXd y,
                                 GpHyperparameters hyperparameters, OutputScaling scaling)
    : space_(std::move(space)),
      x_(std::move(x)),
      y_(std::move(y)),
      hyperparameters_(std::move(hyperparameters)),
      scaling_(scaling) {
  validate(space_);
  check_data(space_, x_, y_);
  check_hyperparameters(hyperparameters_, space_.dimension());
  if (!std::isfinite(scaling_.mean) || !std::isfinite(scaling_.scale) || !(scaling_.scale > 0)) {
    throw std::invalid_argument("gaussian process: output scaling must be finite with scale > 0");
  }
  kernel_ = {hyperparameters_.length_scales, hyperparameters_.signal_variance};
  unit_x_ = to_unit(space_, x_);
  const Eigen::Index n = x_.rows();
  std::optional<CovarianceFactor> f =
      factor_covariance(kernel_.gram(unit_x_, unit_x_) +
                        hyperparameters_.noise_variance * Eigen::MatrixXd::Identity(n, n));
  if (!f) {
    throw std::runtime_error(
        "gaussian process: the covariance of " + std::to_string(n) +
        " points does not factor even with jitter 1e-4 (non-finite hyperparameters, or repeated "
        "points with almost no noise): remove duplicate trials or raise min_noise_variance");
  }
  factor_ = std::move(f->llt);
  jitter_ = f->jitter;
  alpha_ = factor_.solve(((y_.array() - scaling_.mean) / scaling_.scale).matrix());
}

GaussianProcess GaussianProcess::conditioned_on(Eigen::MatrixXd x, Eigen::VectorXd y) const {
  return {space_, std::move(x), std::move(y), hyperparameters_, scaling_};
}

GpPrediction GaussianProcess::predict(const Eigen::VectorXd& x, bool with_gradient) const {
  const Eigen::Index n = unit_x_.rows();
  const Eigen::Index d = unit_x_.cols();
  if (x.size() != d) {
    throw std::invalid_argument("gaussian process: predict at a point of " +
                                std::to_string(x.size()) + " coordinates; the space has " +
                                std::to_string(d));
  }
  const Eigen::VectorXd width = space_.upper - space_.lower;
  const Eigen::VectorXd u = (x - space_.lower).cwiseQuotient(width);
  const Eigen::ArrayXd inverse_square_scale = kernel_.length_scales.array().square().inverse();
  Eigen::VectorXd k(n);
  Eigen::MatrixXd dk(with_gradient ? n : 0, d);  // d k_i / d u
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::ArrayXd delta = u.array() - unit_x_.row(i).transpose().array();
    const double r = std::sqrt((delta.square() * inverse_square_scale).sum());
    k[i] = kernel_.value(r);
    if (with_gradient) {
      dk.row(i) = (-kernel_.slope(r) * delta * inverse_square_scale).matrix().transpose();
    }
  }
  const Eigen::VectorXd v = factor_.matrixL().solve(k);
  const double s2 = scaling_.scale * scaling_.scale;
  GpPrediction p;
  p.mean = scaling_.mean + scaling_.scale * k.dot(alpha_);
  p.variance = s2 * std::max(0.0, kernel_.signal_variance - v.squaredNorm());
  if (with_gradient) {
    const Eigen::VectorXd k_solved = factor_.matrixU().solve(v);  // K^-1 k
    p.mean_gradient = scaling_.scale * (dk.transpose() * alpha_).cwiseQuotient(width);
    p.variance_gradient = -2.0 * s2 * (dk.transpose() * k_solved).cwiseQuotient(width);
  }
  return p;
}

double GaussianProcess::log_marginal_likelihood() const {
  const Eigen::VectorXd z = (y_.array() - scaling_.mean) / scaling_.scale;
  return *optimize::log_marginal_likelihood(unit_x_, z, theta_of(hyperparameters_), nullptr);
}

GaussianProcess fit_gaussian_process(const SearchSpace& space, const Eigen::MatrixXd& x,
                                     const Eigen::VectorXd& y, const GpFitOptions& options,
                                     std::uint64_t seed) {
  validate(space);
  validate(options);
  check_data(space, x, y);
  const Eigen::Index d = space.dimension();
  const OutputScaling scaling = OutputScaling::of(y);
  const Eigen::MatrixXd u = to_unit(space, x);
  const Eigen::VectorXd z = (y.array() - scaling.mean) / scaling.scale;

  Eigen::VectorXd lower(d + 2);
  Eigen::VectorXd upper(d + 2);
  lower << Eigen::VectorXd::Constant(d, std::log(options.min_length_scale)),
      std::log(options.min_signal_variance), std::log(options.min_noise_variance);
  upper << Eigen::VectorXd::Constant(d, std::log(options.max_length_scale)),
      std::log(options.max_signal_variance), std::log(options.max_noise_variance);

  const MarginalLikelihood likelihood(u, z);
  const BoxObjective negative_lml = [&](const Eigen::VectorXd& theta, Eigen::VectorXd& gradient) {
    const std::optional<double> lml = likelihood(theta, &gradient);
    if (!lml || !gradient.allFinite()) {
      return std::numeric_limits<double>::infinity();
    }
    gradient = -gradient;
    return -*lml;
  };

  // The default start: length scales half the box, unit signal, little noise.
  Eigen::VectorXd start(d + 2);
  start << Eigen::VectorXd::Constant(d, std::log(0.5)), 0.0, std::log(1e-3);
  BoxMinimum best{start, std::numeric_limits<double>::infinity(), 0};
  for (int r = 0; r <= options.restarts; ++r) {
    if (r > 0) {
      CounterRng rng(seed, static_cast<std::uint64_t>(r));
      for (Eigen::Index j = 0; j < start.size(); ++j) {
        start[j] = rng.uniform(lower[j], upper[j]);
      }
    }
    const BoxMinimum m = minimize_in_box(negative_lml, start, lower, upper, options.minimizer);
    if (m.value < best.value) {
      best = m;
    }
  }
  if (!std::isfinite(best.value)) {
    throw std::runtime_error("gaussian process fit: the covariance of " + std::to_string(x.rows()) +
                             " points does not factor at any start (repeated points with almost "
                             "no noise?): remove duplicate trials or raise min_noise_variance");
  }
  return {space, x, y, hyperparameters_of(best.x), scaling};
}

}  // namespace acas::offline::optimize
