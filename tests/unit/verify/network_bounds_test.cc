#include "offline/verify/network_bounds.h"

#include <gtest/gtest.h>

#include <random>

namespace acas::offline::verify {
namespace {

// Over random networks and boxes, every sampled input's outputs lie between the symbolic lower
// and upper functions at that input, and double rounding stays within the stated error.
TEST(NetworkBounds, EnclosesEverySampledOutputAndItsFloatEvaluation) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int trial = 0; trial < 40; ++trial) {
    const FloatMlp model = FloatMlp::random({3, 16, 16, 16, 4}, 100 + trial);
    const NetworkBounds bounds(model);
    Box box{Eigen::VectorXd(3), Eigen::VectorXd(3)};
    for (int i = 0; i < 3; ++i) {
      const double a = unit(rng);
      const double w = trial % 2 == 0 ? 0.01 : 0.5 * (unit(rng) + 1.0);
      box.lo(i) = a;
      box.hi(i) = a + w;
    }
    const SymbolicOutputs s = bounds.propagate(box);
    for (int k = 0; k < 300; ++k) {
      Eigen::VectorXd x(3);
      for (int i = 0; i < 3; ++i) {
        x(i) = box.lo(i) + (box.hi(i) - box.lo(i)) * 0.5 * (unit(rng) + 1.0);
      }
      // The exact value, to double precision: the network in double.
      Eigen::VectorXd h = x;
      for (std::size_t l = 0; l < model.num_layers(); ++l) {
        h = model.layers()[l].weights.cast<double>() * h + model.layers()[l].bias.cast<double>();
        if (l + 1 < model.num_layers()) {
          h = h.cwiseMax(0.0);
        }
      }
      Eigen::VectorXd xa(4);
      xa << x, 1.0;
      for (Eigen::Index j = 0; j < 4; ++j) {
        EXPECT_LE(s.lower.row(j).dot(xa), h(j) + 1e-9) << trial;
        EXPECT_GE(s.upper.row(j).dot(xa), h(j) - 1e-9) << trial;
        EXPECT_LE(minimum(s.lower.row(j), box), h(j) + 1e-9) << trial;
        EXPECT_GE(maximum(s.upper.row(j), box), h(j) - 1e-9) << trial;
      }
      // The double evaluation against an extended-precision one: within the stated rounding.
      using Extended = Eigen::Matrix<long double, Eigen::Dynamic, 1>;
      Extended he = x.cast<long double>();
      for (std::size_t l = 0; l < model.num_layers(); ++l) {
        he = model.layers()[l].weights.cast<long double>() * he +
             model.layers()[l].bias.cast<long double>();
        if (l + 1 < model.num_layers()) {
          he = he.cwiseMax(0.0L);
        }
      }
      EXPECT_TRUE(
          ((h.cast<long double>() - he).cwiseAbs().array() <= s.error.cast<long double>().array())
              .all())
          << trial;
    }
  }
}

TEST(NetworkBounds, AreExactOnADegenerateBox) {
  const FloatMlp model = FloatMlp::random({2, 8, 8, 3}, 5);
  const NetworkBounds bounds(model);
  const Eigen::Vector2d x(0.25, -0.5);
  const SymbolicOutputs s = bounds.propagate({x, x});
  const Eigen::VectorXd y = model.forward_normalized(x.cast<float>()).cast<double>();
  for (Eigen::Index j = 0; j < 3; ++j) {
    const Box box{x, x};
    EXPECT_NEAR(minimum(s.lower.row(j), box), y(j), 1e-5);
    EXPECT_NEAR(maximum(s.upper.row(j), box), y(j), 1e-5);
    EXPECT_GT(s.error(j), 0.0);
    EXPECT_LT(s.error(j), 1e-4);
  }
}

}  // namespace
}  // namespace acas::offline::verify
