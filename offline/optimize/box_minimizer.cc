#include "offline/optimize/box_minimizer.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace acas::offline::optimize {

namespace {

constexpr double kArmijo = 1e-4;

// Variables at a bound whose gradient pushes them outward stay where they are this iteration.
Eigen::Array<bool, Eigen::Dynamic, 1> held_at_bound(const Eigen::VectorXd& x,
                                                    const Eigen::VectorXd& g,
                                                    const Eigen::VectorXd& lower,
                                                    const Eigen::VectorXd& upper) {
  return ((x.array() <= lower.array()) && (g.array() > 0)) ||
         ((x.array() >= upper.array()) && (g.array() < 0));
}

// The quasi-Newton direction in the free variables: -H_ff g_f, zero in the held ones. H is
// positive definite, so this is a descent direction whenever some free gradient is non-zero.
Eigen::VectorXd search_direction(const Eigen::MatrixXd& h, const Eigen::VectorXd& g,
                                 const Eigen::Array<bool, Eigen::Dynamic, 1>& held) {
  const Eigen::VectorXd free_g = held.select(0.0, g.array()).matrix();
  const Eigen::VectorXd d = -(h * free_g);
  return held.select(0.0, d.array()).matrix();
}

// BFGS update of the inverse Hessian approximation; skipped when the curvature condition fails
// (s'y not clearly positive), which keeps H positive definite. Returns whether it updated.
bool update_inverse_hessian(Eigen::MatrixXd& h, const Eigen::VectorXd& s, const Eigen::VectorXd& y,
                            bool first) {
  const double sy = s.dot(y);
  if (!(sy > 1e-12 * s.norm() * y.norm())) {
    return false;
  }
  if (first) {  // Shanno-Phua scaling: the first step sets the curvature's scale
    h = Eigen::MatrixXd::Identity(s.size(), s.size()) * (sy / y.squaredNorm());
  }
  const double rho = 1.0 / sy;
  const Eigen::MatrixXd v = Eigen::MatrixXd::Identity(s.size(), s.size()) - rho * y * s.transpose();
  h = v.transpose() * h * v + rho * s * s.transpose();
  return true;
}

}  // namespace

BoxMinimum minimize_in_box(const BoxObjective& f, const Eigen::VectorXd& x0,
                           const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                           const BoxMinimizerOptions& options) {
  if (x0.size() != lower.size() || x0.size() != upper.size() ||
      (lower.array() > upper.array()).any()) {
    throw std::invalid_argument(
        "minimize_in_box: start and bounds must have the same size, lower <= upper");
  }
  const Eigen::Index n = x0.size();
  BoxMinimum result{x0.cwiseMax(lower).cwiseMin(upper), 0.0, 0};
  Eigen::VectorXd g(n);
  result.value = f(result.x, g);
  if (!std::isfinite(result.value)) {
    result.value = std::numeric_limits<double>::infinity();
    return result;
  }
  Eigen::MatrixXd h = Eigen::MatrixXd::Identity(n, n);
  bool first = true;
  Eigen::VectorXd trial_g(n);
  for (; result.iterations < options.max_iterations; ++result.iterations) {
    const auto held = held_at_bound(result.x, g, lower, upper);
    Eigen::VectorXd d = search_direction(h, g, held);
    if (d.lpNorm<Eigen::Infinity>() == 0.0) {
      break;  // a stationary point of the box problem
    }
    if (!(g.dot(d) < 0)) {  // lost positive definiteness to rounding: restart from steepest descent
      h.setIdentity();
      d = search_direction(h, g, held);
    }
    double t = first ? options.initial_step / d.lpNorm<Eigen::Infinity>() : 1.0;
    bool accepted = false;
    Eigen::VectorXd trial_x;
    double trial_value = 0;
    for (int b = 0; b < options.max_backtracks; ++b, t *= 0.5) {
      trial_x = (result.x + t * d).cwiseMax(lower).cwiseMin(upper);
      if ((trial_x - result.x).lpNorm<Eigen::Infinity>() <= options.step_tolerance) {
        break;
      }
      trial_value = f(trial_x, trial_g);
      if (std::isfinite(trial_value) && trial_value < result.value &&
          trial_value <= result.value + kArmijo * g.dot(trial_x - result.x)) {
        accepted = true;
        break;
      }
    }
    if (!accepted) {
      break;
    }
    const Eigen::VectorXd s = trial_x - result.x;
    const bool updated = update_inverse_hessian(h, s, trial_g - g, first);
    first = first && !updated;
    const double decrease = result.value - trial_value;
    result.x = trial_x;
    result.value = trial_value;
    g = trial_g;
    if (s.lpNorm<Eigen::Infinity>() <= options.step_tolerance ||
        decrease <= options.value_tolerance * std::abs(result.value)) {
      ++result.iterations;
      break;
    }
  }
  return result;
}

}  // namespace acas::offline::optimize
