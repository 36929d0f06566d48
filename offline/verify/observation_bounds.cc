#include "offline/verify/observation_bounds.h"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <stdexcept>
#include <string>

namespace acas::offline::verify {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr float kInfF = std::numeric_limits<float>::infinity();

// The builder's threshold of a usable direction and of relative motion, the builder's own.
using obs::kMinSpeedFtS;

float at_most(double v) {
  float f = static_cast<float>(v);
  if (static_cast<double>(f) > v) {
    f = std::nextafter(f, -kInfF);
  }
  return f;
}

float at_least(double v) {
  float f = static_cast<float>(v);
  if (static_cast<double>(f) < v) {
    f = std::nextafter(f, kInfF);
  }
  return f;
}

// The float32 results of an operation whose double result is d: exactly its rounding to float
// when d is the exact result (float32 rounding of the exact value, what the float operation
// gives), otherwise everything the exact value within half a double ulp of d can round to.
Interval enclose(double d, bool exact) {
  if (exact) {
    const auto f = static_cast<float>(d);
    return {f, f};
  }
  return {at_most(std::nextafter(d, -kInf)), at_least(std::nextafter(d, kInf))};
}

Interval sum(float a, float b) {
  // TwoSum: s + e is a + b exactly.
  const double x = a;
  const double y = b;
  const double s = x + y;
  const double yy = s - x;
  const double e = (x - (s - yy)) + (y - yy);
  return enclose(s, e == 0.0);
}

Interval product(float a, float b) {
  // A product of two floats fits a double's 53 bits.
  return enclose(static_cast<double>(a) * static_cast<double>(b), true);
}

Interval quotient(float a, float b) {
  const double q = static_cast<double>(a) / static_cast<double>(b);
  return enclose(q, std::fma(-q, static_cast<double>(b), static_cast<double>(a)) == 0.0);
}

Interval root(float a) {
  const double r = std::sqrt(static_cast<double>(a));
  return enclose(r, std::fma(-r, r, static_cast<double>(a)) == 0.0);
}

Interval span(std::initializer_list<Interval> parts) {
  Interval out{kInfF, -kInfF};
  for (const Interval& p : parts) {
    out = {std::min(out.lo, p.lo), std::max(out.hi, p.hi)};
  }
  return out;
}

Interval point(float v) {
  return {v, v};
}

// x / y for the part of y at or above `floor`, joined with `otherwise` where y may lie below it:
// the builder's branch on a threshold, taken both ways when the interval straddles it.
Interval divide_above(Interval x, Interval y, float floor, Interval otherwise) {
  if (y.hi < floor) {
    return otherwise;
  }
  const Interval q = x / Interval{std::max(y.lo, floor), y.hi};
  return y.lo >= floor ? q : hull(q, otherwise);
}

}  // namespace

Interval operator+(Interval a, Interval b) {
  return span({sum(a.lo, b.lo), sum(a.hi, b.hi)});
}

Interval operator-(Interval a) {
  return {-a.hi, -a.lo};
}

Interval operator-(Interval a, Interval b) {
  return a + (-b);
}

Interval operator*(Interval a, Interval b) {
  return span({product(a.lo, b.lo), product(a.lo, b.hi), product(a.hi, b.lo), product(a.hi, b.hi)});
}

Interval operator/(Interval a, Interval b) {
  if (!(b.lo > 0.0F || b.hi < 0.0F)) {
    return {-kInfF, kInfF};
  }
  return span(
      {quotient(a.lo, b.lo), quotient(a.lo, b.hi), quotient(a.hi, b.lo), quotient(a.hi, b.hi)});
}

Interval square(Interval a) {
  const Interval ends = span({product(a.lo, a.lo), product(a.hi, a.hi)});
  return a.lo <= 0.0F && a.hi >= 0.0F ? Interval{0.0F, ends.hi} : ends;
}

Interval sqrt(Interval a) {
  return span({root(std::max(a.lo, 0.0F)), root(a.hi)});
}

Interval hull(Interval a, Interval b) {
  return span({a, b});
}

Interval clamp(Interval a, float lo, float hi) {
  return {std::clamp(a.lo, lo, hi), std::clamp(a.hi, lo, hi)};
}

obs::OwnshipState ownship_of(const State& s) {
  return {s[0], s[1], s[2]};
}

obs::IntruderTrack intruder_of(const State& s) {
  return {s[3], s[4], s[5], s[6], s[7], s[8]};
}

std::array<float, obs::kFeatureCount> observe(const State& s,
                                              const advisory::AdvisoryState& advisory) {
  std::array<float, obs::kFeatureCount> out{};
  const obs::ObsStatus status =
      obs::build_observation(ownship_of(s), intruder_of(s), advisory, out);
  if (status != obs::ObsStatus::kOk) {
    throw std::invalid_argument(std::string("the observation builder computes no observation (") +
                                obs::to_string(status) +
                                "); keep the state within schemas/observation.md's valid range");
  }
  return out;
}

Box observation_bounds(const Box& states, const advisory::AdvisoryState& advisory) {
  if (states.lo.size() != static_cast<Eigen::Index>(kStateCount) ||
      states.hi.size() != static_cast<Eigen::Index>(kStateCount)) {
    throw std::invalid_argument("a box of encounter states has " + std::to_string(kStateCount) +
                                " variables, this one " + std::to_string(states.lo.size()));
  }
  // Outward, so that a bound that is no float (0.1) still admits the float next to it.
  std::array<Interval, kStateCount> v;
  State centre{};
  for (std::size_t i = 0; i < kStateCount; ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    v[i] = {at_most(states.lo(k)), at_least(states.hi(k))};
    const float limit = i >= 3 && i < 6 ? obs::kMaxAbsPositionFt : obs::kMaxAbsVelocityFtS;
    if (!(v[i].lo >= -limit && v[i].hi <= limit)) {
      throw std::invalid_argument(
          "state variable X_" + std::to_string(i) + " spans [" + std::to_string(states.lo(k)) +
          ", " + std::to_string(states.hi(k)) + "], beyond the builder's +-" +
          std::to_string(limit) + " (schemas/observation.md); narrow the property's box");
    }
    centre[i] = v[i].lo + 0.5F * (v[i].hi - v[i].lo);
  }
  const auto [own_n, own_e, own_u, dn, de, rel_u, int_n, int_e, int_u] = v;

  const Interval own_speed = sqrt(square(own_n) + square(own_e));
  const Interval int_speed = sqrt(square(int_n) + square(int_e));
  const Interval ahead_n = divide_above(own_n, own_speed, kMinSpeedFtS, point(1.0F));
  const Interval ahead_e = divide_above(own_e, own_speed, kMinSpeedFtS, point(0.0F));
  const Interval track_n = divide_above(int_n, int_speed, kMinSpeedFtS, point(1.0F));
  const Interval track_e = divide_above(int_e, int_speed, kMinSpeedFtS, point(0.0F));

  const Interval x = dn * ahead_n + de * ahead_e;
  const Interval y = de * ahead_n - dn * ahead_e;
  const Interval rvn = int_n - own_n;
  const Interval rve = int_e - own_e;
  const Interval vx = rvn * ahead_n + rve * ahead_e;
  const Interval vy = rve * ahead_n - rvn * ahead_e;
  const Interval vz = int_u - own_u;
  const Interval range = sqrt(square(x) + square(y));

  const Interval closing = square(vx) + square(vy);
  const Interval tau =
      clamp(divide_above(-(x * vx + y * vy), closing, kMinSpeedFtS * kMinSpeedFtS, point(0.0F)),
            0.0F, obs::kMaxTauS);
  const Interval mx = x + vx * tau;
  const Interval my = y + vy * tau;

  const float tiniest = std::numeric_limits<float>::denorm_min();
  std::array<Interval, obs::kFeatureCount> f{};
  f[obs::kRelX] = x;
  f[obs::kRelY] = y;
  f[obs::kRelZ] = rel_u;
  f[obs::kRelVx] = vx;
  f[obs::kRelVy] = vy;
  f[obs::kRelVz] = vz;
  f[obs::kRange] = range;
  f[obs::kSinBearing] = divide_above(y, range, tiniest, point(0.0F));
  f[obs::kCosBearing] = divide_above(x, range, tiniest, point(1.0F));
  f[obs::kSinRelHeading] = track_e * ahead_n - track_n * ahead_e;
  f[obs::kCosRelHeading] = track_n * ahead_n + track_e * ahead_e;
  f[obs::kOwnSpeed] = own_speed;
  f[obs::kIntruderSpeed] = int_speed;
  f[obs::kOwnVz] = own_u;
  f[obs::kIntruderVz] = int_u;
  f[obs::kTau] = tau;
  f[obs::kHmd] = sqrt(square(mx) + square(my));
  f[obs::kVmd] = rel_u + vz * tau;
  // The previous advisory's one-hots and the alert time depend on the advisory alone: the
  // builder's own values at any state of the box.
  const std::array<float, obs::kFeatureCount> fixed = observe(centre, advisory);
  for (std::size_t i = obs::kPrevClimb; i < obs::kFeatureCount; ++i) {
    f[i] = point(fixed[i]);
  }
  Box out{Eigen::VectorXd(obs::kFeatureCount), Eigen::VectorXd(obs::kFeatureCount)};
  for (std::size_t i = 0; i < obs::kFeatureCount; ++i) {
    out.lo(static_cast<Eigen::Index>(i)) = f[i].lo;
    out.hi(static_cast<Eigen::Index>(i)) = f[i].hi;
  }
  return out;
}

}  // namespace acas::offline::verify
