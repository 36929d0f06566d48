// Sampling the LLCEM (data/encounter-models/SPEC.md section 3): the initial network once per
// encounter in topological order, the transition network at 1 s steps for the dynamic variables,
// bins turned into values (zero bins exactly 0) and values redrawn within their bin at the
// resample rates. Every draw comes from the caller's counter-based stream, so a sample is a
// function of the stream's key.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "offline/common/counter_rng.h"
#include "offline/llcem/model.h"

namespace acas::offline::llcem {

struct SamplerConfig {
  // Pseudo-count added to every cell of every table (SPEC 3.1): 1 as the original sampler, 0 as
  // the current MATLAB class default.
  double dirichlet_prior = 1.0;
  std::uint32_t duration_s = 50;  // T: seconds of dynamics; SPEC 3.5 uses 50 for cor_v1
};

// An initial variable set to a bin instead of drawn, its probability given its parents
// multiplied into the sample's likelihood (likelihood weighting, SPEC 4.5 (b)).
struct Clamp {
  std::uint32_t variable = 0;
  std::uint32_t bin = 0;
};

struct Sample {
  std::vector<std::uint32_t> bins;  // initial variables at t = 0, 0-based
  std::vector<double> values;       // the same as values; a categorical one as its category 1..r
  // dynamic[d][t]: the value of initial variable model.advances[d] in effect during second t.
  std::vector<std::vector<double>> dynamic;
  double likelihood = 1.0;  // the product over the clamps of P(bin | parents)
};

class Sampler {
 public:
  // Keeps a reference to `model`. Throws std::invalid_argument for a negative or non-finite
  // prior or a zero duration.
  Sampler(const Model& model, const SamplerConfig& config);

  const Model& model() const { return *model_; }
  const SamplerConfig& config() const { return config_; }

  // The initial network only: bins, values and likelihood (dynamic left empty).
  Sample sample_initial(CounterRng& rng, std::span<const Clamp> clamps = {}) const;
  // The initial network, then T - 1 transitions (SPEC 3.3, 3.4). Only the dynamic variables
  // are redrawn within their bins: a static one's resample rate (0 in cor_v1) has no effect.
  Sample sample(CounterRng& rng, std::span<const Clamp> clamps = {}) const;

  // P(initial variable v = bin | its parents' bins in `bins`), prior included. A column whose
  // weights are all zero (possible with prior 0) gives bin 0 certainly, as [R] select_random.
  double probability(std::uint32_t v, std::span<const std::uint32_t> bins, std::uint32_t bin) const;
  // Value of initial variable v during second t (constant for a static variable).
  double value(const Sample& sample, std::uint32_t v, std::uint32_t t) const;

 private:
  std::uint32_t draw(std::span<const double> counts, CounterRng& rng) const;
  double dediscretize(std::uint32_t v, std::uint32_t bin, CounterRng& rng) const;
  void advance(Sample& sample, CounterRng& rng) const;

  const Model* model_;
  SamplerConfig config_;
  std::vector<int> dynamic_slot_;             // per initial variable: index into dynamic or -1
  std::vector<std::uint32_t> dynamic_order_;  // transition variables with a table, topological
};

}  // namespace acas::offline::llcem
