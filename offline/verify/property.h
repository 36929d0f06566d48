// A safety property of a network in the form VNN-LIB poses it: a region of inputs and an unsafe
// set of outputs. The property holds when no input of the region gives an output in the unsafe set.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "offline/model/float_mlp.h"

namespace acas::offline::verify {

// An axis-aligned box of inputs, lo <= x <= hi per input.
struct Box {
  Eigen::VectorXd lo, hi;
};

// coefficients . y <= bound, or < bound when strict.
struct LinearConstraint {
  Eigen::VectorXd coefficients;
  double bound = 0.0;
  bool strict = false;
};

// All of them at once.
using Conjunction = std::vector<LinearConstraint>;

struct Property {
  Eigen::Index inputs = 0;
  Eigen::Index outputs = 0;
  // The input region: the union of these boxes (VNN-LIB's `or` of input boxes, as in ACAS Xu
  // property 6).
  std::vector<Box> regions;
  // The unsafe outputs, in disjunctive normal form: y is unsafe when it meets any conjunction.
  std::vector<Conjunction> unsafe;
  // Where it came from, for messages: the file, or a description.
  std::string source;
};

// Whether y meets `c`; strict constraints are compared strictly.
bool satisfies(const LinearConstraint& c, const Eigen::VectorXd& y);
// The index of the first conjunction of `p.unsafe` that y meets, or -1.
int unsafe_term(const Property& p, const Eigen::VectorXd& y);
// Whether x lies in one of p's input boxes.
bool in_region(const Property& p, const Eigen::VectorXd& x);

// The same property over the network's normalised inputs and raw outputs, for one stated over
// physical inputs (before normalisation) and the reported outputs (after the output affine).
// Throws std::invalid_argument when the counts differ from the model's or the region lies
// outside its input range.
Property to_network_units(const Property& physical, const FloatMlp& model);
// The unsafe set alone: stated over the reported outputs, to the same over the raw ones.
std::vector<Conjunction> to_raw_outputs(std::vector<Conjunction> unsafe, const FloatMlp& model);

}  // namespace acas::offline::verify
