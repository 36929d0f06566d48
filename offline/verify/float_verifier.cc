#include "offline/verify/float_verifier.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <vector>

#include "offline/common/eigen_threads.h"
#include "offline/verify/network_bounds.h"
#include "offline/verify/refutation.h"
#include "offline/verify/shared_search.h"

namespace acas::offline::verify {
namespace {

using Clock = std::chrono::steady_clock;

// A box is not split below a few float32 steps of its inputs: a counterexample is a float32
// input, and where the exact outputs lie within the margin of an unsafe set's boundary no finer
// box decides more (splitting on would cover that boundary with ever more boxes).
double narrowest(double lo, double hi, double region_width) {
  const double eps = std::numeric_limits<float>::epsilon();
  return std::max(4.0 * eps * std::max(std::abs(lo), std::abs(hi)), eps * region_width);
}

struct Outcome {
  bool safe = false;
  std::optional<Eigen::VectorXf> counterexample;
  Eigen::VectorXf outputs;
  bool slope_toward_upper = false;  // the bound decreases toward the split input's upper end
  Eigen::Index split = -1;  // the input to bisect; -1 with neither safe nor a counterexample:
                            // too narrow
};

class Search {
 public:
  Search(const FloatMlp& model, const Property& property, const VerifyOptions& options)
      : model_(model), property_(property), bounds_(model), options_(options) {
    constraints_ = constraint_rows(property.unsafe, property.outputs);
    for (const Box& b : property.regions) {
      widths_.push_back(b.hi - b.lo);
    }
  }

  VerifyResult run() {
    const auto start = Clock::now();
    const bool timed_out = search_shared(
        property_.regions, options_.threads, deadline_after(options_.timeout_seconds),
        [this](Box box, std::vector<Box>& parts) { return step(std::move(box), parts); });
    VerifyResult r;
    r.boxes = boxes_.load();
    r.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    if (counterexample_) {
      r.verdict = Verdict::kViolated;
      r.counterexample = *counterexample_;
      r.outputs = outputs_;
    } else if (timed_out) {
      r.reason = "the time limit of " + std::to_string(options_.timeout_seconds) + " s ran out";
    } else if (narrow_) {
      r.reason =
          "a box reached the float32 resolution of its inputs undecided (the outputs lie "
          "within the rounding margin of the unsafe set's boundary)";
    } else {
      r.verdict = Verdict::kHolds;
    }
    return r;
  }

 private:
  bool step(Box box, std::vector<Box>& parts) {
    const Outcome o = bound(box);
    ++boxes_;
    if (o.counterexample) {
      std::lock_guard lock(mutex_);
      if (!counterexample_) {
        counterexample_ = o.counterexample;
        outputs_ = o.outputs;
      }
      return true;
    }
    if (o.safe) {
      return false;
    }
    if (o.split < 0) {
      narrow_ = true;
      return false;
    }
    // Depth first into the half where the live constraint's bound dips lower, where a
    // counterexample is likelier; the other half waits in the pool.
    Box other = box;
    const double mid = 0.5 * (box.lo(o.split) + box.hi(o.split));
    const bool upper_first = o.slope_toward_upper;
    (upper_first ? box.lo : box.hi)(o.split) = mid;
    (upper_first ? other.hi : other.lo)(o.split) = mid;
    parts.push_back(std::move(other));
    parts.push_back(std::move(box));
    return false;
  }

  // The plain evaluator at x (double, clamped into the box): unsafe or not.
  bool try_point(const Eigen::VectorXd& x, const Box& box, Outcome& o) const {
    Eigen::VectorXf xf = x.cast<float>();
    for (Eigen::Index i = 0; i < xf.size(); ++i) {
      // Rounding to float may leave the box; step back inside.
      while (static_cast<double>(xf(i)) < box.lo(i)) {
        xf(i) = std::nextafter(xf(i), std::numeric_limits<float>::infinity());
      }
      while (static_cast<double>(xf(i)) > box.hi(i)) {
        xf(i) = std::nextafter(xf(i), -std::numeric_limits<float>::infinity());
      }
    }
    if (!in_region(property_, xf.cast<double>())) {
      return false;
    }
    const Eigen::VectorXf y = model_.forward_normalized(xf);
    if (unsafe_term(property_, y.cast<double>()) < 0) {
      return false;
    }
    o.counterexample = xf;
    o.outputs = y;
    return true;
  }

  Outcome bound(const Box& box) const {
    Outcome o;
    const Refutation r = refute(bounds_, constraints_, property_.unsafe, box);
    if (r.safe) {
      o.safe = true;
      return o;
    }
    std::vector<Eigen::VectorXd> candidates{0.5 * (box.lo + box.hi)};
    candidates.insert(candidates.end(), r.corners.begin(), r.corners.end());
    const Eigen::RowVectorXd& best_row = r.live_row;
    for (const Eigen::VectorXd& x : candidates) {
      if (try_point(x, box, o)) {
        return o;
      }
    }
    const std::size_t region = region_of(box);
    double best = -1.0;
    for (Eigen::Index i = 0; i < box.lo.size(); ++i) {
      const double width = box.hi(i) - box.lo(i);
      if (width <= narrowest(box.lo(i), box.hi(i), widths_[region](i))) {
        continue;
      }
      // On ACAS Xu property 4 the slope alone left one input at its full range while the
      // others were split to the float resolution.
      const double score = split_weight(best_row(i), r.live_influence(i), width);
      if (score > best) {
        best = score;
        o.split = i;
        o.slope_toward_upper = best_row(i) < 0.0;
      }
    }
    return o;
  }

  std::size_t region_of(const Box& box) const {
    for (std::size_t r = 0; r < property_.regions.size(); ++r) {
      const Box& b = property_.regions[r];
      if ((box.lo.array() >= b.lo.array()).all() && (box.hi.array() <= b.hi.array()).all()) {
        return r;
      }
    }
    return 0;
  }

  const FloatMlp& model_;
  const Property& property_;
  const NetworkBounds bounds_;
  Eigen::MatrixXd constraints_;  // every constraint of every conjunction, one per row
  const VerifyOptions options_;
  std::vector<Eigen::VectorXd> widths_;

  std::mutex mutex_;
  std::atomic<bool> narrow_{false};
  std::optional<Eigen::VectorXf> counterexample_;
  Eigen::VectorXf outputs_;
  std::atomic<std::size_t> boxes_{0};
};

}  // namespace

VerifyResult verify_float(const FloatMlp& model, const Property& property,
                          const VerifyOptions& options) {
  if (property.inputs != model.input_dim() || property.outputs != model.output_dim()) {
    throw std::invalid_argument(property.source + " speaks of " + std::to_string(property.inputs) +
                                " inputs and " + std::to_string(property.outputs) +
                                " outputs; the network has " + std::to_string(model.input_dim()) +
                                " and " + std::to_string(model.output_dim()));
  }
  // The search's own threads share the cores.
  const SingleThreadedEigen single_threaded;
  return Search(model, property, options).run();
}

}  // namespace acas::offline::verify
