// Minimization of a smooth function within a box: a projected quasi-Newton method (BFGS on the
// variables not held at a bound, Armijo backtracking along the projected path). The surrogate's
// hyperparameter fit and the expected-improvement search both use it; their problems have at most
// a handful of variables, so a dense inverse-Hessian approximation is the simple choice.
//
// Scale-free on purpose: expected improvement can be 1e-9 or 1e3 depending on the objective's
// units, so there is no absolute gradient tolerance. The first step moves at most initial_step
// (in the variables' units); later steps take their scale from the curvature seen so far.
#pragma once

#include <Eigen/Core>
#include <functional>

namespace acas::offline::optimize {

// Returns f(x) and writes its gradient. A non-finite value marks a point the function cannot be
// evaluated at (e.g. a covariance that does not factor); the line search backs off from it.
using BoxObjective = std::function<double(const Eigen::VectorXd& x, Eigen::VectorXd& gradient)>;

struct BoxMinimizerOptions {
  int max_iterations = 200;
  int max_backtracks = 40;
  double initial_step = 0.1;       // largest coordinate move of the first step
  double step_tolerance = 1e-10;   // stop when a step moves no coordinate further than this
  double value_tolerance = 1e-12;  // ... or improves f by less than this fraction of |f|
};

struct BoxMinimum {
  Eigen::VectorXd x;
  double value = 0;  // +infinity if f was not finite at the (clipped) start
  int iterations = 0;
};

// Starts from x0 clipped into [lower, upper]. Throws std::invalid_argument on mismatched sizes or
// lower > upper.
BoxMinimum minimize_in_box(const BoxObjective& f, const Eigen::VectorXd& x0,
                           const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                           const BoxMinimizerOptions& options = {});

}  // namespace acas::offline::optimize
