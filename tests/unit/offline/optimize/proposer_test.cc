// Proposals: batches spread out, pending points are avoided, results are seeded.
#include "offline/optimize/proposer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "offline/optimize/latin_hypercube.h"
#include "tests/unit/offline/optimize/test_util.h"

namespace acas::offline::optimize {
namespace {

// A smooth bowl with its minimum inside the reward space.
Eigen::VectorXd bowl(const Eigen::MatrixXd& x) {
  const Eigen::RowVectorXd center = vec({-0.2, -0.4, -0.7}).transpose();
  return (x.rowwise() - center).rowwise().squaredNorm();
}

struct Data {
  SearchSpace space = cost_box();
  Eigen::MatrixXd x = latin_hypercube(cost_box(), 8, 3, 5);
  Eigen::VectorXd y = bowl(x);
};

TEST(Proposer, EveryStrategySpreadsABatch) {
  const Data d;
  for (PendingStrategy s : {PendingStrategy::kConstantLiarMin, PendingStrategy::kConstantLiarMean,
                            PendingStrategy::kConstantLiarMax, PendingStrategy::kKrigingBeliever}) {
    ProposerOptions o = quick();
    o.pending = s;
    const Proposal p = propose(d.space, d.x, d.y, Eigen::MatrixXd(0, 3), 4, o, 11);
    ASSERT_EQ(p.points.rows(), 4);
    // Distinct from each other and from the data (unit cube here is the reward box scaled by 1).
    EXPECT_GT(min_pairwise_distance(p.points), 0.02) << to_string(s) << "\n" << p.points;
    for (Eigen::Index i = 0; i < 4; ++i) {
      EXPECT_NO_THROW(check_point(d.space, p.points.row(i).transpose(), "proposal"));
      EXPECT_GT((d.x.rowwise() - p.points.row(i)).rowwise().norm().minCoeff(), 1e-3);
    }
  }
}

TEST(Proposer, APendingPointIsNotProposedAgain) {
  const Data d;
  const ProposerOptions o = quick();
  const Proposal alone = propose(d.space, d.x, d.y, Eigen::MatrixXd(0, 3), 1, o, 4);
  const Proposal with_pending = propose(d.space, d.x, d.y, alone.points, 1, o, 4);
  EXPECT_GT((with_pending.points.row(0) - alone.points.row(0)).norm(), 0.02);
}

TEST(Proposer, TheProposalMaximizesExpectedImprovement) {
  const Data d;
  const Proposal p = propose(d.space, d.x, d.y, Eigen::MatrixXd(0, 3), 1, quick(), 2);
  const GaussianProcess gp(d.space, d.x, d.y, p.hyperparameters, p.scaling);
  const double best = d.y.minCoeff();
  const Eigen::MatrixXd dense = latin_hypercube(d.space, 20000, 77);
  double dense_best = 0;
  for (Eigen::Index i = 0; i < dense.rows(); ++i) {
    dense_best = std::max(
        dense_best, expected_improvement_at(gp, dense.row(i).transpose(), best, 0.0, nullptr));
  }
  EXPECT_GT(p.expected_improvement[0], 0.0);
  EXPECT_GE(p.expected_improvement[0], dense_best);
  EXPECT_DOUBLE_EQ(p.expected_improvement[0],
                   expected_improvement_at(gp, p.points.row(0).transpose(), best, 0.0, nullptr));
}

TEST(Proposer, SameSeedSameProposals) {
  const Data d;
  const ProposerOptions o = quick();
  const Eigen::MatrixXd pending = d.x.topRows(0);
  EXPECT_EQ(propose(d.space, d.x, d.y, pending, 2, o, 9).points,
            propose(d.space, d.x, d.y, pending, 2, o, 9).points);
}

TEST(Proposer, StrategyNamesRoundTrip) {
  for (PendingStrategy s : {PendingStrategy::kConstantLiarMin, PendingStrategy::kConstantLiarMean,
                            PendingStrategy::kConstantLiarMax, PendingStrategy::kKrigingBeliever}) {
    EXPECT_EQ(pending_strategy_from_string(to_string(s)), s);
  }
  try {
    pending_strategy_from_string("liar");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("kriging_believer"), std::string::npos);
  }
}

TEST(Proposer, BadInputsRaise) {
  const Data d;
  const ProposerOptions o = quick();
  const Eigen::MatrixXd none(0, 3);
  EXPECT_THROW(propose(d.space, d.x.topRows(1), d.y.head(1), none, 1, o, 0), std::invalid_argument);
  EXPECT_THROW(propose(d.space, d.x, d.y, none, 0, o, 0), std::invalid_argument);
  Eigen::MatrixXd outside = d.x.topRows(1);
  outside(0, 1) = 0.5;
  EXPECT_THROW(propose(d.space, d.x, d.y, outside, 1, o, 0), std::invalid_argument);
  Eigen::VectorXd failed = d.y;
  failed[3] = std::nan("");
  EXPECT_THROW(propose(d.space, d.x, failed, none, 1, o, 0), std::invalid_argument);
  ProposerOptions bad = o;
  bad.min_distance = -1;
  EXPECT_THROW(propose(d.space, d.x, d.y, none, 1, bad, 0), std::invalid_argument);
}

}  // namespace
}  // namespace acas::offline::optimize
