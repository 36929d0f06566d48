// ONNX import and export of MLPs: Gemm's attributes, MatMul+Add, Sub/Div folding into the input
// normalization, refusals naming the node, malformed bytes, and export -> import giving back
// the network bit for bit. The real library's view of our files is in
// tests/integration/onnx_roundtrip_test.py.
#include "offline/onnx/onnx_model.h"

#include <gtest/gtest.h>

#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "tests/support/throws.h"

namespace acas::offline {
namespace {

using acas::testing::throws_with;

OnnxTensor tensor(const std::string& name, std::vector<std::int64_t> dims,
                  std::vector<float> values) {
  return {name, std::move(dims), kOnnxFloat, std::move(values), {}, false};
}

OnnxNode node(const std::string& name, const std::string& op, std::vector<std::string> inputs,
              const std::string& output, std::vector<OnnxAttribute> attributes = {}) {
  return {name, op, "", std::move(inputs), {output}, std::move(attributes)};
}

OnnxAttribute int_attribute(const std::string& name, std::int64_t value) {
  return {name, kOnnxAttributeInt, 0.0F, value, std::nullopt};
}

OnnxAttribute float_attribute(const std::string& name, float value) {
  return {name, kOnnxAttributeFloat, value, 0, std::nullopt};
}

// A model x [batch, inputs] -> the last node's output, with the given nodes and initializers,
// passed through the wire format so that every test also decodes what it built.
FloatMlp import(std::vector<OnnxNode> nodes, std::vector<OnnxTensor> initializers,
                std::int64_t inputs, bool one_d_input = false) {
  OnnxModelProto m;
  m.ir_version = 7;
  m.opsets = {{"", 13}};
  m.graph.name = "g";
  m.graph.inputs = {one_d_input ? OnnxValueInfo{"x", kOnnxFloat, {inputs}, {""}}
                                : OnnxValueInfo{"x", kOnnxFloat, {-1, inputs}, {"batch", ""}}};
  m.graph.outputs = {{nodes.back().outputs.front(), kOnnxFloat, {-1, 1}, {"batch", ""}}};
  m.graph.nodes = std::move(nodes);
  m.graph.initializers = std::move(initializers);
  const std::vector<std::uint8_t> bytes = encode_onnx_model(m);
  return import_onnx(bytes, "test.onnx", mlp::OutputRule::kArgMax);
}

// Layer 0: 2 inputs -> 3 outputs (then Relu); layer 1: 3 -> 1.
std::vector<OnnxTensor> two_layers() {
  return {tensor("w0", {3, 2}, {1, 2, 3, 4, 5, 6}), tensor("b0", {3}, {0.5F, -1, 2}),
          tensor("w1", {1, 3}, {1, -1, 0.5F}), tensor("b1", {1}, {0.25F})};
}

std::vector<OnnxNode> two_gemms(const std::string& first_input = "x") {
  return {node("l0", "Gemm", {first_input, "w0", "b0"}, "h0", {int_attribute("transB", 1)}),
          node("r0", "Relu", {"h0"}, "a0"),
          node("l1", "Gemm", {"a0", "w1", "b1"}, "y", {int_attribute("transB", 1)})};
}

TEST(OnnxImport, GemmWithTransBIsRowPerOutput) {
  const FloatMlp m = import(two_gemms(), two_layers(), 2);
  ASSERT_EQ(m.num_layers(), 2U);
  EXPECT_EQ(m.input_dim(), 2);
  Eigen::MatrixXf w0(3, 2);
  w0 << 1, 2, 3, 4, 5, 6;
  EXPECT_EQ(m.layers()[0].weights, w0);
  EXPECT_EQ(m.layers()[0].bias, Eigen::Vector3f(0.5F, -1, 2));
  // x = (1, -1): h0 = (-1+0.5, -1-1, -1+2) -> relu (0, 0, 1) -> 0.5 + 0.25.
  EXPECT_FLOAT_EQ(m.forward_one(Eigen::Vector2f(1, -1))[0], 0.75F);
  EXPECT_EQ(m.rule(), mlp::OutputRule::kArgMax);
  EXPECT_EQ(m.output().scale, Eigen::VectorXf::Ones(1));
}

TEST(OnnxImport, GemmWithoutTransBAndAlphaBetaScales) {
  // B is inputs x outputs without transB; Y = alpha * X B + beta * C.
  std::vector<OnnxTensor> t = {tensor("w0", {2, 3}, {1, 3, 5, 2, 4, 6}),
                               tensor("b0", {1, 3}, {0.5F, -1, 2}), two_layers()[2],
                               two_layers()[3]};
  std::vector<OnnxNode> nodes = two_gemms();
  nodes[0].attributes = {float_attribute("alpha", 2.0F), float_attribute("beta", -0.5F)};
  const FloatMlp m = import(nodes, t, 2);
  Eigen::MatrixXf w0(3, 2);
  w0 << 2, 4, 6, 8, 10, 12;
  EXPECT_EQ(m.layers()[0].weights, w0);
  EXPECT_EQ(m.layers()[0].bias, Eigen::Vector3f(-0.25F, 0.5F, -1));
  // A scalar C broadcasts over the outputs.
  t[1] = tensor("b0", {}, {4.0F});
  EXPECT_EQ(import(nodes, t, 2).layers()[0].bias, Eigen::Vector3f(-2, -2, -2));
}

TEST(OnnxImport, MatMulThenAddIsOneLayer) {
  const std::vector<OnnxNode> nodes = {
      node("m0", "MatMul", {"x", "w0t"}, "p0"),
      node("a0", "Add", {"b0", "p0"}, "h0"),
      node("r0", "Relu", {"h0"}, "a0"),
      node("f", "Flatten", {"a0"}, "f0"),
      node("i", "Identity", {"f0"}, "i0"),
      node("l1", "Gemm", {"i0", "w1", "b1"}, "y", {int_attribute("transB", 1)})};
  std::vector<OnnxTensor> t = two_layers();
  t[0] = tensor("w0t", {2, 3}, {1, 3, 5, 2, 4, 6});  // MatMul's B is inputs x outputs
  const FloatMlp m = import(nodes, t, 2);
  const FloatMlp gemm = import(two_gemms(), two_layers(), 2);
  EXPECT_EQ(m.layers()[0].weights, gemm.layers()[0].weights);
  EXPECT_EQ(m.layers()[0].bias, gemm.layers()[0].bias);
}

TEST(OnnxImport, ConstantTimesVectorIsALayerOnAOneDimensionalInput) {
  // sisl/NNet's nnet2onnx: W x + b with W outputs x inputs, on an input of shape [inputs].
  const std::vector<OnnxNode> nodes = {
      node("m0", "MatMul", {"w0", "x"}, "p0"), node("a0", "Add", {"p0", "b0"}, "h0"),
      node("r0", "Relu", {"h0"}, "a0"), node("m1", "MatMul", {"w1", "a0"}, "p1"),
      node("a1", "Add", {"p1", "b1"}, "y")};
  const FloatMlp m = import(nodes, two_layers(), 2, true);
  const FloatMlp gemm = import(two_gemms(), two_layers(), 2);
  for (std::size_t l = 0; l < 2; ++l) {
    EXPECT_EQ(m.layers()[l].weights, gemm.layers()[l].weights);
    EXPECT_EQ(m.layers()[l].bias, gemm.layers()[l].bias);
  }
  EXPECT_TRUE(
      throws_with<std::runtime_error>([&] { import(nodes, two_layers(), 2); },
                                      {"node 'm0' (MatMul) multiplies a constant by the data"}));
}

TEST(OnnxImport, SubAndDivFoldIntoTheInputNormalization) {
  std::vector<OnnxNode> nodes = two_gemms("n1");
  nodes.insert(nodes.begin(),
               {node("sub", "Sub", {"x", "mean"}, "n0"), node("div", "Div", {"n0", "std"}, "n1")});
  std::vector<OnnxTensor> t = two_layers();
  t.push_back(tensor("mean", {2}, {10, -20}));
  t.push_back(tensor("std", {1, 2}, {2, 4}));
  const FloatMlp m = import(nodes, t, 2);
  EXPECT_EQ(m.input().mean, Eigen::Vector2f(10, -20));
  EXPECT_EQ(m.input().range, Eigen::Vector2f(2, 4));
  const FloatMlp plain = import(two_gemms(), two_layers(), 2);
  const Eigen::Vector2f x(12, -24);
  EXPECT_EQ(m.forward_one(x), plain.forward_one(Eigen::Vector2f(1, -1)));
  EXPECT_LT(m.input().lo[0], -1e38F);  // no clamp known: left open
  // The same mean from a Constant node instead of an initializer.
  std::vector<OnnxNode> with_constant = nodes;
  OnnxAttribute value{"value", 4, 0.0F, 0, tensor("", {2}, {10, -20})};
  with_constant.insert(with_constant.begin(), node("c", "Constant", {}, "mean_c", {value}));
  with_constant[1].inputs[1] = "mean_c";
  EXPECT_EQ(import(with_constant, t, 2).input().mean, Eigen::Vector2f(10, -20));
  // Div first, then Sub: x / s - c = (x - c s) / s. A scalar applies to every input.
  nodes[0] = node("div", "Div", {"x", "s"}, "n0");
  nodes[1] = node("sub", "Sub", {"n0", "c"}, "n1");
  t.push_back(tensor("s", {}, {4}));
  t.push_back(tensor("c", {2}, {1, -2}));
  const FloatMlp swapped = import(nodes, t, 2);
  EXPECT_EQ(swapped.input().mean, Eigen::Vector2f(4, -8));
  EXPECT_EQ(swapped.input().range, Eigen::Vector2f(4, 4));
}

TEST(OnnxImport, RefusesWhatIsNotAnMlpNamingTheNode) {
  auto refuses = [](std::vector<OnnxNode> nodes, std::vector<OnnxTensor> t, const char* what) {
    EXPECT_TRUE(
        throws_with<std::runtime_error>([&] { import(nodes, t, 2); }, {"test.onnx: ", what}));
  };
  std::vector<OnnxNode> sigmoid = two_gemms();
  sigmoid[1] = node("act/Sigmoid", "Sigmoid", {"h0"}, "a0");
  refuses(sigmoid, two_layers(), "node 'act/Sigmoid' (Sigmoid) is not supported");

  std::vector<OnnxNode> late_sub = two_gemms();
  late_sub.push_back(node("late", "Sub", {"y", "b1"}, "z"));
  refuses(late_sub, two_layers(), "node 'late' (Sub) comes after the first layer");

  std::vector<OnnxNode> trans_a = two_gemms();
  trans_a[0].attributes.push_back(int_attribute("transA", 1));
  refuses(trans_a, two_layers(), "node 'l0' (Gemm) has transA = 1");

  std::vector<OnnxNode> final_relu = two_gemms();
  final_relu.push_back(node("out_relu", "Relu", {"y"}, "z"));
  refuses(final_relu, two_layers(), "passes through a Relu (node 'out_relu' (Relu))");

  std::vector<OnnxNode> branch = two_gemms();
  branch[2].inputs[0] = "h0";  // skips the Relu: not a chain
  refuses(branch, two_layers(), "node 'l1' (Gemm) reads 'h0'");

  std::vector<OnnxTensor> wide = two_layers();
  wide[2] = tensor("w1", {1, 4}, {1, 2, 3, 4});
  refuses(two_gemms(), wide, "node 'l1' (Gemm) takes 4 inputs, the layer before gives 3");

  std::vector<OnnxTensor> doubles = two_layers();
  doubles[0].data_type = 11;
  refuses(two_gemms(), doubles, "tensor 'w0' has data type 11");
}

TEST(OnnxImport, TruncatedAndGarbageBytesGiveAClearError) {
  OnnxModelProto m = onnx_from_mlp(FloatMlp::random({4, 8, 3}, 1), false);
  const std::vector<std::uint8_t> bytes = encode_onnx_model(m);
  // Every strict prefix fails: mid-field as truncated, at a field boundary as incomplete.
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    const std::vector<std::uint8_t> prefix(bytes.begin(), bytes.begin() + n);
    EXPECT_THROW(import_onnx(prefix, "cut.onnx", mlp::OutputRule::kArgMax), std::runtime_error)
        << n;
  }
  const std::vector<std::uint8_t> half(bytes.begin(), bytes.begin() + bytes.size() / 2);
  EXPECT_TRUE(throws_with<std::runtime_error>(
      [&] { import_onnx(half, "cut.onnx", mlp::OutputRule::kArgMax); },
      {"cut.onnx: byte ", "truncated"}));
  std::mt19937 rng(7);
  std::vector<std::uint8_t> garbage(4096);
  for (int trial = 0; trial < 200; ++trial) {
    for (std::uint8_t& b : garbage) {
      b = static_cast<std::uint8_t>(rng());
    }
    EXPECT_THROW(import_onnx(garbage, "noise.onnx", mlp::OutputRule::kArgMax), std::runtime_error);
  }
  const std::string text = "numLayers,inputSize\n";  // e.g. an NNet file given by mistake
  const std::vector<std::uint8_t> nnet(text.begin(), text.end());
  EXPECT_THROW(import_onnx(nnet, "x.nnet", mlp::OutputRule::kArgMax), std::runtime_error);
}

TEST(OnnxExport, ImportGivesBackTheNetworkExactly) {
  const FloatMlp random = FloatMlp::random({5, 16, 16, 9}, 3, mlp::OutputRule::kArgMin);
  InputNormalization norm = random.input();
  norm.mean << 1, -2, 3, 0.5F, 1e4F;
  norm.range << 2, 0.25F, 6, 1, 3e3F;
  const FloatMlp original(random.layers(), norm, random.output(), random.rule(), 0);
  for (const bool physical : {false, true}) {
    const OnnxModelProto proto = onnx_from_mlp(original, physical);
    const FloatMlp back =
        import_onnx(encode_onnx_model(proto), "ours.onnx", mlp::OutputRule::kArgMin);
    ASSERT_EQ(back.num_layers(), original.num_layers());
    for (std::size_t l = 0; l < original.num_layers(); ++l) {
      EXPECT_EQ(back.layers()[l].weights, original.layers()[l].weights);
      EXPECT_EQ(back.layers()[l].bias, original.layers()[l].bias);
    }
    EXPECT_EQ(back.input().mean, physical ? original.input().mean : Eigen::VectorXf::Zero(5));
    EXPECT_EQ(back.input().range, physical ? original.input().range : Eigen::VectorXf::Ones(5));
    EXPECT_EQ(proto.graph.nodes.size(), (physical ? 2U : 0U) + 5U);  // 3 Gemm, 2 Relu
  }
}

}  // namespace
}  // namespace acas::offline
