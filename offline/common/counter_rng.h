// Random numbers keyed by (seed, stream): every encounter, environment episode and minibatch
// draws from its own stream, so results do not depend on how work is split across threads or on
// the order in which it runs (DESIGN.md, "Offline rules").
//
// The stream's state is SplitMix64 (Steele, Lea, Flood 2014) started from a hash of the key; its
// outputs pass BigCrush, and the 2^64 period is far beyond any stream's use here.
#pragma once

#include <cmath>
#include <cstdint>

namespace acas::offline {

class CounterRng {
 public:
  CounterRng(std::uint64_t seed, std::uint64_t stream)
      : state_(mix(mix(seed ^ 0x6A09E667F3BCC909ULL) ^ (stream * 0x9E3779B97F4A7C15ULL))) {}

  std::uint64_t next() {
    state_ += 0x9E3779B97F4A7C15ULL;
    return mix(state_);
  }
  // Uniform in [0, 1), 53 random bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Uniform integer in [0, n), n > 0 (Lemire's multiply-shift; the bias is below 2^-32 for the
  // small n used here).
  std::uint64_t below(std::uint64_t n) {
    return static_cast<std::uint64_t>((static_cast<unsigned __int128>(next()) * n) >> 64);
  }
  bool bernoulli(double p) { return uniform() < p; }
  // Whole seconds >= 1 with the given mean (geometric), for Markov-chain segment lengths.
  std::uint32_t geometric_seconds(double mean) {
    if (mean <= 1.0) {
      return 1;
    }
    const double p = 1.0 / mean;
    const double u = 1.0 - uniform();  // (0, 1]
    return 1 + static_cast<std::uint32_t>(std::floor(std::log(u) / std::log1p(-p)));
  }

  std::uint64_t state() const { return state_; }
  void set_state(std::uint64_t state) { state_ = state; }

 private:
  static std::uint64_t mix(std::uint64_t z) {
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  std::uint64_t state_;
};

}  // namespace acas::offline
