// NNet export: what write_nnet() writes, read_nnet() reads back as the same network, bit for bit;
// what NNet cannot hold is refused.
#include "offline/nnet/nnet_writer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "offline/nnet/nnet_reader.h"

namespace acas::offline {
namespace {

void expect_same_network(const FloatMlp& a, const FloatMlp& b) {
  ASSERT_EQ(a.num_layers(), b.num_layers());
  for (std::size_t l = 0; l < a.num_layers(); ++l) {
    EXPECT_EQ(a.layers()[l].weights, b.layers()[l].weights) << "layer " << l;
    EXPECT_EQ(a.layers()[l].bias, b.layers()[l].bias) << "layer " << l;
  }
  EXPECT_EQ(a.input().lo, b.input().lo);
  EXPECT_EQ(a.input().hi, b.input().hi);
  EXPECT_EQ(a.input().mean, b.input().mean);
  EXPECT_EQ(a.input().range, b.input().range);
  EXPECT_EQ(a.output().scale, b.output().scale);
  EXPECT_EQ(a.output().offset, b.output().offset);
}

FloatMlp read_back(const FloatMlp& model) {
  std::istringstream text(write_nnet(model));
  return read_nnet(text, "written.nnet");
}

TEST(NnetWriter, AcasXuNetworkReadsBackIdentical) {
  const FloatMlp net = read_nnet(std::filesystem::path(ACAS_TEST_DATA_DIR) / "nnet" /
                                 "ACASXU_run2a_1_1_batch_2000.nnet");
  const FloatMlp back = read_back(net);
  expect_same_network(net, back);
  EXPECT_EQ(back.rule(), mlp::OutputRule::kArgMin);
}

TEST(NnetWriter, EveryFloatSurvivesTheText) {
  FloatMlp model = FloatMlp::random({3, 4, 2}, 11);
  DenseLayer& layer = model.layer(0);
  layer.weights(0, 0) = std::numeric_limits<float>::denorm_min();
  layer.weights(1, 0) = std::numeric_limits<float>::max();
  layer.weights(2, 0) = 1.0F / 3.0F;
  layer.weights(3, 0) = -0.0F;
  layer.bias(0) = std::nextafter(1.0F, 2.0F);
  InputNormalization norm = model.input();
  norm.lo.fill(std::numeric_limits<float>::lowest());  // what an ONNX import leaves open
  norm.mean << 0.1F, -7, 12345.678F;
  const FloatMlp odd(model.layers(), norm,
                     {Eigen::VectorXf::Constant(2, 0.7F), Eigen::VectorXf::Constant(2, -3)},
                     model.rule(), 0);
  expect_same_network(odd, read_back(odd));
  EXPECT_NE(write_nnet(odd).find("advisory of this network is the maximum output"),
            std::string::npos);
}

TEST(NnetWriter, RefusesPerOutputAffine) {
  const FloatMlp random = FloatMlp::random({3, 4, 2}, 11);
  const FloatMlp per_output(random.layers(), random.input(),
                            {Eigen::Vector2f(1, 2), Eigen::Vector2f(0, 0)}, random.rule(), 0);
  EXPECT_THROW(write_nnet(per_output), std::invalid_argument);
}

}  // namespace
}  // namespace acas::offline
