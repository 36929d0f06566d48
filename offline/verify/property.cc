#include "offline/verify/property.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace acas::offline::verify {

bool satisfies(const LinearConstraint& c, const Eigen::VectorXd& y) {
  const double lhs = c.coefficients.dot(y);
  return c.strict ? lhs < c.bound : lhs <= c.bound;
}

int unsafe_term(const Property& p, const Eigen::VectorXd& y) {
  for (std::size_t k = 0; k < p.unsafe.size(); ++k) {
    bool all = true;
    for (const LinearConstraint& c : p.unsafe[k]) {
      all = all && satisfies(c, y);
    }
    if (all) {
      return static_cast<int>(k);
    }
  }
  return -1;
}

bool in_region(const Property& p, const Eigen::VectorXd& x) {
  for (const Box& b : p.regions) {
    if ((x.array() >= b.lo.array()).all() && (x.array() <= b.hi.array()).all()) {
      return true;
    }
  }
  return false;
}

std::vector<Conjunction> to_raw_outputs(std::vector<Conjunction> unsafe, const FloatMlp& model) {
  // c . (scale * raw + offset) <= d  <=>  (c * scale) . raw <= d - c . offset
  const Eigen::VectorXd scale = model.output().scale.cast<double>();
  const Eigen::VectorXd offset = model.output().offset.cast<double>();
  for (Conjunction& term : unsafe) {
    for (LinearConstraint& c : term) {
      c.bound -= c.coefficients.dot(offset);
      c.coefficients = c.coefficients.cwiseProduct(scale);
    }
  }
  return unsafe;
}

Property to_network_units(const Property& physical, const FloatMlp& model) {
  if (physical.inputs != model.input_dim() || physical.outputs != model.output_dim()) {
    throw std::invalid_argument(physical.source + " speaks of " + std::to_string(physical.inputs) +
                                " inputs and " + std::to_string(physical.outputs) +
                                " outputs; the network has " + std::to_string(model.input_dim()) +
                                " and " + std::to_string(model.output_dim()));
  }
  const InputNormalization& n = model.input();
  const Eigen::VectorXd lo = n.lo.cast<double>();
  const Eigen::VectorXd hi = n.hi.cast<double>();
  const Eigen::VectorXd mean = n.mean.cast<double>();
  const Eigen::VectorXd range = n.range.cast<double>();
  Property p = physical;
  p.regions.clear();
  const double inf = std::numeric_limits<double>::infinity();
  for (const Box& b : physical.regions) {
    // The network clamps physical inputs to [lo, hi] before normalising them, so the region's
    // image is that of its part inside [lo, hi]; one step outward absorbs the rounding.
    const Eigen::VectorXd blo = b.lo.cwiseMax(lo);
    const Eigen::VectorXd bhi = b.hi.cwiseMin(hi);
    if ((blo.array() > bhi.array()).any()) {
      continue;
    }
    Box out{(blo - mean).cwiseQuotient(range), (bhi - mean).cwiseQuotient(range)};
    for (Eigen::Index i = 0; i < out.lo.size(); ++i) {
      out.lo(i) = std::nextafter(out.lo(i), -inf);
      out.hi(i) = std::nextafter(out.hi(i), inf);
    }
    p.regions.push_back(std::move(out));
  }
  if (p.regions.empty()) {
    throw std::invalid_argument(physical.source +
                                ": the input region lies outside the network's input range");
  }
  p.unsafe = to_raw_outputs(physical.unsafe, model);
  return p;
}

}  // namespace acas::offline::verify
