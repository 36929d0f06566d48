#include "offline/verify/refutation.h"

#include <limits>

namespace acas::offline::verify {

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
  const LinearLowerBounds lower = bounds.lower_bounds(bounds.relax(box), box, rows);
  double best_gap = -std::numeric_limits<double>::infinity();
  Eigen::Index row = 0;
  for (const Conjunction& term : unsafe) {
    bool refuted = false;
    double term_gap = -std::numeric_limits<double>::infinity();
    Eigen::RowVectorXd term_row;
    Eigen::RowVectorXd sum = Eigen::RowVectorXd::Zero(box.lo.size() + 1);
    for (const LinearConstraint& c : term) {
      const Eigen::RowVectorXd f = lower.functions.row(row);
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
      }
    }
    if (refuted) {
      continue;
    }
    r.corners.push_back(minimizing_corner(sum, box));
    if (term_gap > best_gap) {
      best_gap = term_gap;
      r.live_row = term_row;
    }
  }
  r.safe = r.live_row.size() == 0;
  return r;
}

}  // namespace acas::offline::verify
