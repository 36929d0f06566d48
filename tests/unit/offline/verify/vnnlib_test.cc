#include "offline/verify/vnnlib.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>
#include <string>

namespace acas::offline::verify {
namespace {

const std::string kHeader =
    "(declare-const X_0 Real)\n(declare-const X_1 Real)\n"
    "(declare-const Y_0 Real)\n(declare-const Y_1 Real)\n";

// The message of the error parse_vnnlib throws, or "" when it accepts the text.
std::string error_of(const std::string& text) {
  try {
    parse_vnnlib(text, "p.vnnlib");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(Vnnlib, ReadsBoundsAndALinearOutputConstraint) {
  const Property p = parse_vnnlib(kHeader +
                                      "; a comment\n"
                                      "(assert (<= X_0 0.5)) (assert (>= X_0 -0.5))\n"
                                      "(assert (<= X_1 1e-1)) (assert (>= (- X_1) -0.2))\n"
                                      "(assert (>= X_1 0))\n"
                                      "(assert (<= (+ Y_0 (* 2 Y_1)) (- 3 1)))\n",
                                  "p");
  ASSERT_EQ(p.inputs, 2);
  ASSERT_EQ(p.outputs, 2);
  ASSERT_EQ(p.regions.size(), 1U);
  EXPECT_DOUBLE_EQ(p.regions[0].lo(0), -0.5);
  EXPECT_DOUBLE_EQ(p.regions[0].hi(0), 0.5);
  EXPECT_DOUBLE_EQ(p.regions[0].lo(1), 0.0);
  EXPECT_DOUBLE_EQ(p.regions[0].hi(1), 0.1);  // the tighter of 0.1 and 0.2
  ASSERT_EQ(p.unsafe.size(), 1U);
  ASSERT_EQ(p.unsafe[0].size(), 1U);
  EXPECT_DOUBLE_EQ(p.unsafe[0][0].coefficients(0), 1.0);
  EXPECT_DOUBLE_EQ(p.unsafe[0][0].coefficients(1), 2.0);
  EXPECT_DOUBLE_EQ(p.unsafe[0][0].bound, 2.0);
  EXPECT_FALSE(p.unsafe[0][0].strict);
}

TEST(Vnnlib, OrOfAndsBecomesDisjunctiveNormalForm) {
  const Property p =
      parse_vnnlib(kHeader +
                       "(assert (or (and (<= X_0 0) (>= X_0 -1)) (and (<= X_0 1) (>= X_0 0.5))))\n"
                       "(assert (and (<= X_1 1) (>= X_1 0)))\n"
                       "(assert (or (and (<= Y_0 Y_1) (> Y_0 1)) (< Y_1 0)))\n"
                       "(assert (>= Y_0 -5))\n",
                   "p");
  ASSERT_EQ(p.regions.size(), 2U);
  EXPECT_DOUBLE_EQ(p.regions[1].lo(0), 0.5);
  EXPECT_DOUBLE_EQ(p.regions[1].hi(1), 1.0);
  ASSERT_EQ(p.unsafe.size(), 2U);
  EXPECT_EQ(p.unsafe[0].size(), 3U);  // Y_0 <= Y_1, Y_0 > 1, Y_0 >= -5
  EXPECT_EQ(p.unsafe[1].size(), 2U);
  // Y_0 > 1 reads -Y_0 < -1.
  EXPECT_TRUE(p.unsafe[0][1].strict);
  EXPECT_DOUBLE_EQ(p.unsafe[0][1].coefficients(0), -1.0);
  EXPECT_DOUBLE_EQ(p.unsafe[0][1].bound, -1.0);
  EXPECT_EQ(unsafe_term(p, Eigen::Vector2d(2.0, 3.0)), 0);
  EXPECT_EQ(unsafe_term(p, Eigen::Vector2d(0.0, -1.0)), 1);
  EXPECT_EQ(unsafe_term(p, Eigen::Vector2d(1.0, 3.0)), -1);  // 1 > 1 is false
  EXPECT_TRUE(in_region(p, Eigen::Vector2d(0.75, 0.5)));
  EXPECT_FALSE(in_region(p, Eigen::Vector2d(0.25, 0.5)));
}

TEST(Vnnlib, RefusesWhatItDoesNotReadWithTheLine) {
  const std::string box =
      "(assert (<= X_0 1)) (assert (>= X_0 0))\n(assert (<= X_1 1)) (assert (>= X_1 0))\n";
  struct Case {
    std::string text, expected;
  };
  const Case cases[] = {
      {kHeader + box + "(assert (<= (* Y_0 Y_1) 1))\n", "p.vnnlib:7: a product of two variables"},
      {kHeader + box + "(assert (<= (+ X_0 Y_0) 1))\n", "p.vnnlib:7: a formula that mixes inputs"},
      {kHeader + box + "(assert (<= (+ X_0 X_1) 1))\n(assert (<= Y_0 0))\n",
       "p.vnnlib:7: an input constraint that is not a bound of one X_i"},
      {kHeader + box + "(assert (= Y_0 Y_1))\n", "p.vnnlib:7: unsupported operator '='"},
      {kHeader + box + "(assert (<= Y_0 Z))\n", "p.vnnlib:7: 'Z' is neither a declared name"},
      {kHeader + box + "(check-sat)\n", "p.vnnlib:7: unsupported command 'check-sat'"},
      {kHeader + box, "no assertion over the outputs"},
      {kHeader + "(assert (<= X_0 1))\n(assert (<= Y_0 0))\n", "X_0 has no lower bound"},
      {kHeader + box + "(assert (< X_0 1))\n(assert (<= Y_0 0))\n",
       "p.vnnlib:7: a strict bound of an input"},
      {"(declare-const X_1 Real)\n(declare-const Y_0 Real)\n", "X_0 is not declared"},
      {"(declare-const X_0 Int)\n", "p.vnnlib:1: declare-const takes a name and the sort Real"},
      {kHeader + box + "(assert (<= Y_0 1)\n", "p.vnnlib:7: '(' is never closed"},
      {kHeader + box + "(assert (<= X_0 0.5)) (assert (>= X_0 0.75)) (assert (<= Y_0 0))\n",
       "the input region is empty"},
  };
  for (const Case& c : cases) {
    const std::string error = error_of(c.text);
    EXPECT_NE(error.find(c.expected), std::string::npos) << c.text << "\ngave: " << error;
    EXPECT_NE(error.find("the VNN-LIB subset read here"), std::string::npos) << error;
  }
}

// A region alone (acas verify --mirror): inputs only, no unsafe set; one that declares outputs
// is refused with the line of the declaration, and an ordinary property still needs its outputs.
TEST(Vnnlib, ReadsARegionAlone) {
  const std::string region =
      "(declare-const X_0 Real)\n(assert (>= X_0 -1))\n(assert (<= X_0 2))\n";
  const Property p = parse_vnnlib(region, "r.vnnlib", true);
  EXPECT_EQ(p.inputs, 1);
  EXPECT_EQ(p.outputs, 0);
  ASSERT_EQ(p.regions.size(), 1U);
  EXPECT_EQ(p.regions[0].hi(0), 2.0);
  EXPECT_TRUE(p.unsafe.empty());
  try {
    parse_vnnlib(region + "(declare-const Y_0 Real)\n", "r.vnnlib", true);
    ADD_FAILURE() << "a region with outputs was read";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("r.vnnlib:4: a region declares no Y_j"), std::string::npos)
        << e.what();
  }
  EXPECT_NE(error_of(region).find("no Y_i is declared"), std::string::npos) << error_of(region);
}

// Every ACAS Xu property file of the repository reads, over 5 normalised inputs and 5 outputs,
// with the number of input boxes and unsafe conjunctions its definition gives.
TEST(Vnnlib, ReadsTheAcasXuPropertiesOfTheRepository) {
  const std::filesystem::path dir = std::filesystem::path(ACAS_PROPERTIES_DIR) / "acasxu";
  const std::size_t boxes[] = {1, 1, 1, 1, 1, 2, 1, 1, 1, 1};
  const std::size_t terms[] = {1, 1, 1, 1, 4, 4, 2, 3, 4, 4};
  for (int k = 1; k <= 10; ++k) {
    const Property p = read_vnnlib(dir / ("prop_" + std::to_string(k) + ".vnnlib"));
    EXPECT_EQ(p.inputs, 5) << k;
    EXPECT_EQ(p.outputs, 5) << k;
    EXPECT_EQ(p.regions.size(), boxes[k - 1]) << k;
    EXPECT_EQ(p.unsafe.size(), terms[k - 1]) << k;
    for (const Box& b : p.regions) {
      EXPECT_TRUE((b.lo.array() >= -0.6).all() && (b.hi.array() <= 0.7).all()) << k;
    }
  }
}

}  // namespace
}  // namespace acas::offline::verify
