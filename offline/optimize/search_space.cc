#include "offline/optimize/search_space.h"

#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>

namespace acas::offline::optimize {

namespace {

std::string field(const SearchSpace& space, const char* bound, Eigen::Index k) {
  std::ostringstream out;
  out << "search space: " << bound << "[" << k << "]";
  if (static_cast<std::size_t>(k) < space.names.size()) {
    out << " (" << space.names[static_cast<std::size_t>(k)] << ")";
  }
  return out.str();
}

}  // namespace

void validate(const SearchSpace& space) {
  const Eigen::Index d = space.dimension();
  if (d < 1) {
    throw std::invalid_argument("search space: needs at least one parameter (lower is empty)");
  }
  if (space.upper.size() != d || static_cast<Eigen::Index>(space.names.size()) != d) {
    throw std::invalid_argument("search space: names, lower and upper must have the same size (" +
                                std::to_string(space.names.size()) + ", " + std::to_string(d) +
                                ", " + std::to_string(space.upper.size()) + ")");
  }
  std::set<std::string> seen;
  for (Eigen::Index k = 0; k < d; ++k) {
    const std::string& name = space.names[static_cast<std::size_t>(k)];
    if (name.empty()) {
      throw std::invalid_argument("search space: names[" + std::to_string(k) + "] is empty");
    }
    if (!seen.insert(name).second) {
      throw std::invalid_argument("search space: names[" + std::to_string(k) + "] '" + name +
                                  "' appears twice");
    }
    if (!std::isfinite(space.lower[k])) {
      throw std::invalid_argument(field(space, "lower", k) + " is not finite");
    }
    if (!std::isfinite(space.upper[k])) {
      throw std::invalid_argument(field(space, "upper", k) + " is not finite");
    }
    if (!(space.lower[k] < space.upper[k])) {
      throw std::invalid_argument(
          field(space, "upper", k) + " = " + std::to_string(space.upper[k]) +
          " must be greater than lower = " + std::to_string(space.lower[k]));
    }
  }
}

void check_point(const SearchSpace& space, const Eigen::VectorXd& point, const std::string& what) {
  if (point.size() != space.dimension()) {
    throw std::invalid_argument(what + " has " + std::to_string(point.size()) +
                                " coordinates; the search space has " +
                                std::to_string(space.dimension()));
  }
  for (Eigen::Index k = 0; k < point.size(); ++k) {
    if (!std::isfinite(point[k]) || point[k] < space.lower[k] || point[k] > space.upper[k]) {
      throw std::invalid_argument(what + ": " + space.names[static_cast<std::size_t>(k)] + " = " +
                                  std::to_string(point[k]) + " is outside [" +
                                  std::to_string(space.lower[k]) + ", " +
                                  std::to_string(space.upper[k]) + "]");
    }
  }
}

Eigen::MatrixXd to_unit(const SearchSpace& space, const Eigen::MatrixXd& points) {
  const Eigen::RowVectorXd width = (space.upper - space.lower).transpose();
  return (points.rowwise() - space.lower.transpose()).array().rowwise() / width.array();
}

Eigen::MatrixXd from_unit(const SearchSpace& space, const Eigen::MatrixXd& unit_points) {
  const Eigen::RowVectorXd width = (space.upper - space.lower).transpose();
  return (unit_points.array().rowwise() * width.array()).matrix().rowwise() +
         space.lower.transpose();
}

Eigen::VectorXd clip_to_space(const SearchSpace& space, const Eigen::VectorXd& point) {
  return point.cwiseMax(space.lower).cwiseMin(space.upper);
}

}  // namespace acas::offline::optimize
