#include "offline/tune/overrides.h"

#include <stdexcept>
#include <string>

#include "offline/optimize/latin_hypercube.h"

namespace acas::offline::tune {

Eigen::MatrixXd linear_sweep(const optimize::SearchSpace& space, const Eigen::VectorXd& from,
                             const Eigen::VectorXd& to, Eigen::Index count, bool include_ends) {
  validate(space);
  optimize::check_point(space, from, "linear sweep: from");
  optimize::check_point(space, to, "linear sweep: to");
  const Eigen::Index minimum = include_ends ? 2 : 1;
  if (count < minimum) {
    throw std::invalid_argument("linear sweep: count must be at least " + std::to_string(minimum) +
                                (include_ends ? " with the ends included" : ""));
  }
  Eigen::MatrixXd points(count, space.dimension());
  for (Eigen::Index i = 0; i < count; ++i) {
    const double t = include_ends ? static_cast<double>(i) / static_cast<double>(count - 1)
                                  : static_cast<double>(i + 1) / static_cast<double>(count + 1);
    // The box is convex and both ends lie in it; clipping only removes rounding.
    points.row(i) = optimize::clip_to_space(space, from + t * (to - from)).transpose();
  }
  return points;
}

Eigen::MatrixXd box_samples(const optimize::SearchSpace& space, const Eigen::VectorXd& center,
                            const Eigen::VectorXd& half_widths, Eigen::Index count,
                            std::uint64_t seed) {
  validate(space);
  optimize::check_point(space, center, "box samples: center");
  if (half_widths.size() != space.dimension() || !half_widths.allFinite() ||
      (half_widths.array() < 0).any()) {
    throw std::invalid_argument("box samples: half_widths must be " +
                                std::to_string(space.dimension()) + " finite values >= 0");
  }
  if (count < 1) {
    throw std::invalid_argument("box samples: count must be >= 1");
  }
  const Eigen::VectorXd lower = (center - half_widths).cwiseMax(space.lower);
  const Eigen::VectorXd upper = (center + half_widths).cwiseMin(space.upper);
  const Eigen::MatrixXd unit = optimize::latin_hypercube(count, space.dimension(), seed);
  const Eigen::RowVectorXd width = (upper - lower).transpose();
  return (unit.array().rowwise() * width.array()).matrix().rowwise() + lower.transpose();
}

}  // namespace acas::offline::tune
