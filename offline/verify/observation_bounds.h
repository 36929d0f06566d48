// Bounds of the observation (runtime/core/obs/observation.h) over a box of encounter states:
// interval arithmetic that mirrors obs::build_observation operation by operation, each result
// rounded outward to float, so the feature box it gives holds the float32 observation the
// builder computes for every float32 state of the box (offline/verify/README.md, "Properties
// over the encounter state").
#pragma once

#include <array>
#include <cstddef>

#include "offline/verify/property.h"
#include "runtime/core/advisory/advisory_state.h"
#include "runtime/core/obs/observation.h"

namespace acas::offline::verify {

// Floats between lo and hi, both included; infinite ends where nothing tighter is known.
struct Interval {
  float lo = 0.0F;
  float hi = 0.0F;
};

// Every float32 result of a float32 operation on operands in the intervals (round to nearest):
// the ends are computed in double, widened by a double ulp against that rounding, and rounded
// outward to float. Rounding is monotone, so the float result of any operands lies between the
// rounded results at the ends.
Interval operator+(Interval a, Interval b);
Interval operator-(Interval a, Interval b);
Interval operator-(Interval a);
Interval operator*(Interval a, Interval b);
Interval operator/(Interval a, Interval b);  // [-inf, inf] unless b's ends share a sign
Interval square(Interval a);                 // x * x with one operand: never below 0
Interval sqrt(Interval a);                   // a.lo >= 0
Interval hull(Interval a, Interval b);
Interval clamp(Interval a, float lo, float hi);

// The nine numbers obs::build_observation takes, in the order a state property names them
// X_0..X_8: ownship velocity north, east, up (ft/s); intruder position relative to the ownship
// north, east, up (ft); intruder velocity north, east, up (ft/s).
inline constexpr std::size_t kStateCount = 9;
using State = std::array<float, kStateCount>;
obs::OwnshipState ownship_of(const State& s);
obs::IntruderTrack intruder_of(const State& s);

// The observation the builder computes for one state; throws std::invalid_argument naming the
// status when it computes none (a state beyond the builder's valid range).
std::array<float, obs::kFeatureCount> observe(const State& s,
                                              const advisory::AdvisoryState& advisory);

// A box of kStateCount states (double ends) to the box of features of all its float32 states.
// Throws std::invalid_argument when the box reaches beyond the builder's valid range, where it
// computes no observation.
Box observation_bounds(const Box& states, const advisory::AdvisoryState& advisory);

}  // namespace acas::offline::verify
