// Metrics of an encounter set under its source's own distribution (schemas/metrics.md): the two
// strata of every set (encounters with and without a nominal NMAC), each encounter with its
// likelihood weight, combined by the strata's natural weights. Intervals are Wilson intervals
// per stratum at its Kish effective sample size, combined by MOVER (Zou and Donner's method of
// variance estimates recovery): they stay proper at zero events, where a normal interval
// collapses to a point.
#pragma once

#include <array>
#include <cstddef>
#include <span>

namespace acas::offline {

// A share with its 95 % interval.
struct Interval {
  double value = 0.0;
  double lo = 0.0;
  double hi = 0.0;
};

// The 95 % Wilson score interval of `events` successes in `trials`; both may be fractional (a
// weighted stratum's events and Kish effective size). At 0 and at `trials` it ends exactly at 0
// and 1.
Interval wilson_interval(double events, double trials);

// What one stratum holds of one metric: its encounters, the sum of their weights and of their
// squares, and, for the metric, the number of encounters with the event and the sum of their
// weights.
struct StratumTally {
  std::size_t encounters = 0;
  std::size_t events = 0;
  double weight = 0.0;
  double weight_squared = 0.0;
  double event_weight = 0.0;
};

// The strata's weighted rates combined by their shares of the total weight, with the MOVER
// interval of that sum. Strata without encounters take no part.
Interval stratified_proportion(std::span<const StratumTally> strata);

// Kish's effective sample size of weights whose sum and sum of squares these are.
double effective_size(double weight, double weight_squared);

}  // namespace acas::offline
