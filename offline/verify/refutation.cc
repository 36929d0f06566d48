#include "offline/verify/refutation.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace acas::offline::verify {
namespace {

// Whether a nonnegative combination of a conjunction's constraints, none refuted alone, is
// refuted by their lower bounds: sum_i lambda_i (c_i . y - d_i) <= 0 wherever all of them hold,
// while sum_i lambda_i (f_i(x) - m_i - d_i) bounds it from below (Farkas). Where the unsafe set's
// constraints are nearly met on different sides of the box (COC near the best of two
// advisories, each better than it on one side) no one constraint is refuted and the combination
// is. The weights are sought by exponentiated subgradient ascent on the combination's least
// value over the box, a concave piecewise-linear function of them; any weights found are checked
// with the rounding of the check itself bounded, so the search needs no exactness.
// `terms` are the constraints' lower bounds, each with its margin and limit folded into its
// constant: f_i(x) - m_i - d_i, rounding aside (`magnitude` bounds each term's constants' size).
bool refuted_by_combination(const std::vector<Eigen::RowVectorXd>& terms,
                            const std::vector<double>& magnitude, const Box& box) {
  const auto n = static_cast<Eigen::Index>(terms.size());
  const Eigen::Index d = box.lo.size();
  Eigen::VectorXd lambda = Eigen::VectorXd::Constant(n, 1.0 / static_cast<double>(n));
  const Eigen::VectorXd x_magnitude = box.lo.cwiseAbs().cwiseMax(box.hi.cwiseAbs());
  for (int iteration = 0; iteration < 40; ++iteration) {
    Eigen::RowVectorXd combined = Eigen::RowVectorXd::Zero(d + 1);
    double size = 0.0;
    for (Eigen::Index i = 0; i < n; ++i) {
      combined += lambda(i) * terms[i];
      size += lambda(i) * (terms[i].head(d).cwiseAbs().dot(x_magnitude) + magnitude[i]);
    }
    // The least value is computed with n products and sums per coefficient and d + 1 more per
    // term; a coefficient whose rounded sign picks the wrong end is within the same error, so
    // twice the bound covers it.
    const double rounding = 2.0 * rounding_gamma(n + d + 4) * size;
    if (minimum(combined, box) > rounding) {
      return true;
    }
    const Eigen::VectorXd x = minimizing_corner(combined, box);
    Eigen::VectorXd value(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      value(i) = terms[i].head(d).dot(x) + terms[i](d);
    }
    const double scale = value.cwiseAbs().maxCoeff();
    if (!(scale > 0.0)) {
      return false;
    }
    // Weight shifts toward the constraints that the current combination's worst corner meets
    // least, as in the multiplicative-weights method for such games.
    lambda = lambda.array() * (value.array() / scale).exp();
    lambda /= lambda.sum();
  }
  return false;
}

// The constraints' lower bounds under the relaxation's own lower slopes and under the chord's
// slope u / (u - l) for every unstable ReLU, each row taking whichever gives the larger least
// value over the box. Any slope in [0, 1] bounds ReLU from below, so both are sound for the same
// pre-activation bounds; the best slope per neuron depends on the constraint (alpha-CROWN
// optimises it), and these two choices, substituted once more for a handful of rows, recover
// part of that at the cost of one small substitution.
LinearLowerBounds best_lower_bounds(const NetworkBounds& bounds, const Relaxation& relaxation,
                                    const Box& box, const Eigen::MatrixXd& rows) {
  LinearLowerBounds best = bounds.lower_bounds(relaxation, box, rows);
  Relaxation chord = relaxation;
  for (LayerRelaxation& layer : chord.layers) {
    for (Eigen::Index i = 0; i < layer.upper_intercept.size(); ++i) {
      if (layer.upper_intercept(i) > 0.0) {
        layer.lower_slope(i) = layer.upper_slope(i);
      }
    }
  }
  const LinearLowerBounds other = bounds.lower_bounds(chord, box, rows);
  for (Eigen::Index r = 0; r < rows.rows(); ++r) {
    if (minimum(other.functions.row(r), box) - other.margin(r) >
        minimum(best.functions.row(r), box) - best.margin(r)) {
      best.functions.row(r) = other.functions.row(r);
      best.margin(r) = other.margin(r);
      best.influence.row(r) = other.influence.row(r);
    }
  }
  return best;
}

}  // namespace

Eigen::MatrixXd constraint_rows(const std::vector<Conjunction>& unsafe, Eigen::Index outputs) {
  std::size_t rows = 0;
  for (const Conjunction& term : unsafe) {
    rows += term.size();
  }
  Eigen::MatrixXd out(static_cast<Eigen::Index>(rows), outputs);
  Eigen::Index row = 0;
  for (const Conjunction& term : unsafe) {
    for (const LinearConstraint& c : term) {
      out.row(row++) = c.coefficients.transpose();
    }
  }
  return out;
}

Refutation refute(const NetworkBounds& bounds, const Eigen::MatrixXd& rows,
                  const std::vector<Conjunction>& unsafe, const Box& box) {
  Refutation r;
  const LinearLowerBounds lower = best_lower_bounds(bounds, bounds.relax(box), box, rows);
  double best_gap = -std::numeric_limits<double>::infinity();
  Eigen::Index row = 0;
  for (const Conjunction& term : unsafe) {
    bool refuted = false;
    double term_gap = -std::numeric_limits<double>::infinity();
    Eigen::RowVectorXd term_row, term_influence;
    Eigen::RowVectorXd sum = Eigen::RowVectorXd::Zero(box.lo.size() + 1);
    std::vector<Eigen::RowVectorXd> terms;
    std::vector<double> magnitude;
    for (const LinearConstraint& c : term) {
      const Eigen::RowVectorXd f = lower.functions.row(row);
      terms.push_back(f);
      terms.back()(box.lo.size()) -= lower.margin(row) + c.bound;
      magnitude.push_back(std::abs(f(box.lo.size())) + lower.margin(row) + std::abs(c.bound));
      // How far the least value of c . y stays above the bound: > 0 refutes the constraint.
      const double gap = minimum(f, box) - lower.margin(row) - c.bound;
      ++row;
      if (gap > 0.0) {
        refuted = true;
      }
      sum += f;
      if (gap > term_gap) {
        term_gap = gap;
        term_row = f;
        term_influence = lower.influence.row(row - 1);
      }
    }
    if (refuted || (terms.size() > 1 && refuted_by_combination(terms, magnitude, box))) {
      continue;
    }
    r.corners.push_back(minimizing_corner(sum, box));
    if (term_gap > best_gap) {
      best_gap = term_gap;
      r.live_row = term_row;
      r.live_influence = term_influence;
    }
  }
  r.safe = r.live_row.size() == 0;
  return r;
}

}  // namespace acas::offline::verify
