// Constrained proposals (Gardner et al. 2014): on an objective whose unconstrained minimum lies
// where a constraint fails, plain EI goes there and constrained EI stays feasible; the
// acquisition's gradient is exact; with no feasible point yet, the search goes where the
// constraint likely holds.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "offline/optimize/latin_hypercube.h"
#include "offline/optimize/proposer.h"
#include "tests/unit/offline/optimize/test_util.h"

namespace acas::offline::optimize {
namespace {

SearchSpace unit_square() {
  return {{"a", "b"}, Eigen::VectorXd::Zero(2), Eigen::VectorXd::Ones(2)};
}

// The objective's minimum, (0.85, 0.85), breaks the constraint a + b <= 1; the constrained minimum
// is (0.5, 0.5).
double objective(const Eigen::VectorXd& x) {
  return (x[0] - 0.85) * (x[0] - 0.85) + (x[1] - 0.85) * (x[1] - 0.85);
}
double constraint(const Eigen::VectorXd& x) {
  return x[0] + x[1];
}
constexpr double kLimit = 1.0;

struct Search {
  int infeasible_proposals = 0;
  double best_feasible = INFINITY;
};

// Sequential proposals from a seeded design, each evaluated before the next.
Search run_search(const Eigen::MatrixXd& design, int proposals, bool constrained) {
  Eigen::MatrixXd x = design;
  Eigen::VectorXd y(x.rows());
  Eigen::VectorXd c(x.rows());
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    y[i] = objective(x.row(i).transpose());
    c[i] = constraint(x.row(i).transpose());
  }
  Search s;
  for (int n = 0; n < proposals; ++n) {
    const std::vector<OutcomeConstraint> constraints =
        constrained ? std::vector<OutcomeConstraint>{{"a + b", c, kLimit}}
                    : std::vector<OutcomeConstraint>{};
    const Proposal p = propose(unit_square(), x, y, Eigen::MatrixXd(0, 2), 1, quick(),
                               CounterRng(3, static_cast<std::uint64_t>(n)).next(), constraints);
    const Eigen::VectorXd point = p.points.row(0).transpose();
    x.conservativeResize(x.rows() + 1, Eigen::NoChange);
    x.row(x.rows() - 1) = point.transpose();
    y.conservativeResize(y.size() + 1);
    y[y.size() - 1] = objective(point);
    c.conservativeResize(c.size() + 1);
    c[c.size() - 1] = constraint(point);
    if (constraint(point) > kLimit) {
      ++s.infeasible_proposals;
    } else {
      s.best_feasible = std::min(s.best_feasible, objective(point));
    }
  }
  return s;
}

TEST(ConstrainedProposer, AvoidsTheInfeasibleRegionWherePlainEiGoes) {
  // Four feasible points and two infeasible ones, none near either minimum.
  Eigen::MatrixXd design(6, 2);
  design << 0.1, 0.2, 0.3, 0.05, 0.15, 0.6, 0.55, 0.3, 0.9, 0.4, 0.35, 0.95;
  // Measured: plain EI puts all 10 proposals beyond a + b = 1 and finds no feasible point;
  // constrained EI puts none there and reaches the constrained minimum, 0.245.
  const Search plain = run_search(design, 10, false);
  const Search constrained = run_search(design, 10, true);
  EXPECT_GE(plain.infeasible_proposals, 8);
  EXPECT_LE(constrained.infeasible_proposals, 1);
  EXPECT_LT(constrained.best_feasible, 0.25);
  EXPECT_LT(constrained.best_feasible, plain.best_feasible);
}

TEST(ConstrainedProposer, WithoutAFeasiblePointGoesWhereTheConstraintHolds) {
  Eigen::MatrixXd x(5, 2);
  x << 0.7, 0.8, 0.9, 0.6, 0.6, 0.9, 0.95, 0.95, 0.8, 0.5;
  Eigen::VectorXd y(5), c(5);
  for (Eigen::Index i = 0; i < 5; ++i) {
    y[i] = objective(x.row(i).transpose());
    c[i] = constraint(x.row(i).transpose());
  }
  const Proposal p =
      propose(unit_square(), x, y, Eigen::MatrixXd(0, 2), 1, quick(), 5, {{"a + b", c, kLimit}});
  EXPECT_LE(constraint(p.points.row(0).transpose()), kLimit) << p.points;
  EXPECT_GT(p.feasibility[0], 0.5);
}

// A pending point is believed at the surrogates' means, its constraint's included: the
// improvement it will resolve is not offered again (on this noise-free objective the surrogate is
// so sure of the boundary that the next point is only a step along it).
TEST(ConstrainedProposer, PendingPointsAreBelievedAndProposalsSeeded) {
  const Eigen::MatrixXd x = latin_hypercube(unit_square(), 8, 4);
  Eigen::VectorXd y(8), c(8);
  for (Eigen::Index i = 0; i < 8; ++i) {
    y[i] = objective(x.row(i).transpose());
    c[i] = constraint(x.row(i).transpose());
  }
  const std::vector<OutcomeConstraint> constraints = {{"a + b", c, kLimit}};
  const ProposerOptions o = quick();
  const Proposal alone = propose(unit_square(), x, y, Eigen::MatrixXd(0, 2), 1, o, 6, constraints);
  const Proposal with_pending = propose(unit_square(), x, y, alone.points, 1, o, 6, constraints);
  EXPECT_GT(alone.feasibility[0], 0.9);
  EXPECT_LT(with_pending.expected_improvement[0], 0.2 * alone.expected_improvement[0]);
  EXPECT_GT((with_pending.points.row(0) - alone.points.row(0)).norm(), 1e-3);
  const Proposal batch = propose(unit_square(), x, y, Eigen::MatrixXd(0, 2), 3, o, 6, constraints);
  EXPECT_EQ(batch.points,
            propose(unit_square(), x, y, Eigen::MatrixXd(0, 2), 3, o, 6, constraints).points);
  EXPECT_GT(min_pairwise_distance(batch.points), 1e-3) << batch.points;
  // Without constraints every point is feasible.
  EXPECT_EQ(propose(unit_square(), x, y, Eigen::MatrixXd(0, 2), 2, o, 6).feasibility,
            Eigen::VectorXd::Ones(2));
}

TEST(ConstrainedProposer, AcquisitionGradientMatchesFiniteDifferences) {
  const Eigen::MatrixXd x = latin_hypercube(unit_square(), 8, 9);
  Eigen::VectorXd y(8), c(8);
  for (Eigen::Index i = 0; i < 8; ++i) {
    y[i] = objective(x.row(i).transpose());
    c[i] = constraint(x.row(i).transpose());
  }
  const GpHyperparameters h{vec({0.4, 0.5}), 1.0, 1e-6};
  const GaussianProcess gp(unit_square(), x, y, h, OutputScaling::of(y));
  const GaussianProcess cgp(unit_square(), x, c, h, OutputScaling::of(c));
  const std::vector<ConstraintSurrogate> limits = {{&cgp, kLimit}};
  for (const std::optional<double> best :
       {std::optional<double>(y.minCoeff()), std::optional<double>()}) {
    for (const Eigen::VectorXd& at : {vec({0.3, 0.45}), vec({0.62, 0.41}), vec({0.2, 0.9})}) {
      Eigen::VectorXd g;
      acquisition_at(gp, limits, best, 0.0, at, &g);
      for (Eigen::Index k = 0; k < 2; ++k) {
        const double step = 1e-6;
        Eigen::VectorXd up = at, down = at;
        up[k] += step;
        down[k] -= step;
        const double fd = (acquisition_at(gp, limits, best, 0.0, up, nullptr) -
                           acquisition_at(gp, limits, best, 0.0, down, nullptr)) /
                          (2 * step);
        EXPECT_NEAR(g[k], fd, 1e-5 * (1 + std::abs(fd))) << at.transpose() << " d" << k;
      }
    }
  }
  EXPECT_THROW(acquisition_at(gp, {}, std::nullopt, 0.0, vec({0.5, 0.5}), nullptr),
               std::invalid_argument);
}

TEST(ConstrainedProposer, AConstraintWithoutAValuePerTrialRaises) {
  const Eigen::MatrixXd x = latin_hypercube(unit_square(), 4, 2);
  const Eigen::VectorXd y = Eigen::VectorXd::LinSpaced(4, 0, 1);
  EXPECT_THROW(propose(unit_square(), x, y, Eigen::MatrixXd(0, 2), 1, quick(), 1,
                       {{"short", Eigen::VectorXd::Zero(3), 1.0}}),
               std::invalid_argument);
  EXPECT_THROW(propose(unit_square(), x, y, Eigen::MatrixXd(0, 2), 1, quick(), 1,
                       {{"no limit", Eigen::VectorXd::Zero(4), NAN}}),
               std::invalid_argument);
}

}  // namespace
}  // namespace acas::offline::optimize
