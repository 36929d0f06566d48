// The box the optimizer searches: one named parameter per dimension with its bounds. Every other
// part of offline/optimize takes points in these units (rows of a matrix, one column per parameter)
// and maps them to the unit cube itself, so the surrogate's length scales and the optimizer's
// tolerances mean the same thing whatever the bounds are.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace acas::offline::optimize {

struct SearchSpace {
  std::vector<std::string> names;
  Eigen::VectorXd lower;
  Eigen::VectorXd upper;

  Eigen::Index dimension() const { return lower.size(); }
};

// Throws std::invalid_argument naming the field: no dimension, names and bounds of different
// sizes, an empty or repeated name, a bound that is not finite, or lower >= upper.
void validate(const SearchSpace& space);

// Throws std::invalid_argument naming `what`, the coordinate and the bounds when `point` has the
// wrong size, is not finite or lies outside the box.
void check_point(const SearchSpace& space, const Eigen::VectorXd& point, const std::string& what);

// Points are rows. to_unit maps the box onto [0, 1]^d, from_unit back.
Eigen::MatrixXd to_unit(const SearchSpace& space, const Eigen::MatrixXd& points);
Eigen::MatrixXd from_unit(const SearchSpace& space, const Eigen::MatrixXd& unit_points);
Eigen::VectorXd clip_to_space(const SearchSpace& space, const Eigen::VectorXd& point);

}  // namespace acas::offline::optimize
