#include "offline/eval/stratified_estimate.h"

#include <algorithm>
#include <cmath>

namespace acas::offline {

namespace {

constexpr double kZ95 = 1.959963984540054;

}  // namespace

Interval wilson_interval(double events, double trials) {
  Interval p;
  if (!(trials > 0.0)) {
    return p;
  }
  const double z2 = kZ95 * kZ95;
  const double phat = std::clamp(events / trials, 0.0, 1.0);
  const double denom = 1.0 + z2 / trials;
  const double center = (phat + z2 / (2.0 * trials)) / denom;
  const double half =
      kZ95 * std::sqrt(phat * (1.0 - phat) / trials + z2 / (4.0 * trials * trials)) / denom;
  p.value = phat;
  // At 0 and at n the interval ends exactly at 0 and 1; rounding must not move them.
  p.lo = phat == 0.0 ? 0.0 : std::max(0.0, center - half);
  p.hi = phat == 1.0 ? 1.0 : std::min(1.0, center + half);
  return p;
}

double effective_size(double weight, double weight_squared) {
  return weight_squared > 0.0 ? weight * weight / weight_squared : 0.0;
}

Interval stratified_proportion(std::span<const StratumTally> strata) {
  double total = 0.0;
  for (const StratumTally& s : strata) {
    total += s.weight;
  }
  Interval out;
  if (!(total > 0.0)) {
    return out;
  }
  // MOVER for a weighted sum of independent proportions: each stratum's distance from its
  // estimate to its own Wilson limit stands for its variance on that side, so the combined
  // interval is as asymmetric as its parts and never narrower than the largest of them.
  double below = 0.0;
  double above = 0.0;
  for (const StratumTally& s : strata) {
    if (s.encounters == 0 || !(s.weight > 0.0)) {
      continue;
    }
    const double share = s.weight / total;
    const double rate = s.event_weight / s.weight;
    const double n = effective_size(s.weight, s.weight_squared);
    const Interval w = wilson_interval(rate * n, n);
    out.value += share * w.value;
    below += share * share * (w.value - w.lo) * (w.value - w.lo);
    above += share * share * (w.hi - w.value) * (w.hi - w.value);
  }
  out.lo = std::max(0.0, out.value - std::sqrt(below));
  out.hi = std::min(1.0, out.value + std::sqrt(above));
  return out;
}

}  // namespace acas::offline
