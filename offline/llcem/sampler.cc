#include "offline/llcem/sampler.h"

#include <cmath>
#include <stdexcept>

namespace acas::offline::llcem {

Sampler::Sampler(const Model& model, const SamplerConfig& config)
    : model_(&model), config_(config), dynamic_slot_(model.initial.size(), -1) {
  if (!std::isfinite(config.dirichlet_prior) || config.dirichlet_prior < 0.0) {
    throw std::invalid_argument("dirichlet_prior must be a finite number >= 0");
  }
  if (config.duration_s == 0) {
    throw std::invalid_argument("duration_s must be at least 1");
  }
  for (std::size_t d = 0; d < model.advances.size(); ++d) {
    dynamic_slot_[model.advances[d]] = static_cast<int>(d);
  }
  for (const std::uint32_t v : model.transition.order) {
    if (model.transition.has_table(v)) {
      dynamic_order_.push_back(v);
    }
  }
}

// [R] select_random: the first bin whose cumulative weight exceeds u times the total.
std::uint32_t Sampler::draw(std::span<const double> counts, CounterRng& rng) const {
  const double alpha = config_.dirichlet_prior;
  double total = 0.0;
  for (const double c : counts) {
    total += c + alpha;
  }
  if (total <= 0.0) {
    return 0;
  }
  const double target = rng.uniform() * total;
  double cumulative = 0.0;
  for (std::uint32_t k = 0; k < counts.size(); ++k) {
    cumulative += counts[k] + alpha;
    if (cumulative > target) {
      return k;
    }
  }
  // Rounding can leave the sum a hair below the target: the last bin with any weight.
  std::uint32_t k = static_cast<std::uint32_t>(counts.size()) - 1;
  while (k > 0 && counts[k] + alpha <= 0.0) {
    --k;
  }
  return k;
}

double Sampler::probability(std::uint32_t v, std::span<const std::uint32_t> bins,
                            std::uint32_t bin) const {
  const Network& net = model_->initial;
  const std::span<const double> counts = net.counts_of(v, net.column(v, bins));
  const double alpha = config_.dirichlet_prior;
  double total = 0.0;
  for (const double c : counts) {
    total += c + alpha;
  }
  if (total <= 0.0) {
    return bin == 0 ? 1.0 : 0.0;
  }
  return (counts[bin] + alpha) / total;
}

// A uniform draw within the bin, or exactly 0 in the bin straddling 0 (SPEC 1.3, 3.4).
double Sampler::dediscretize(std::uint32_t v, std::uint32_t bin, CounterRng& rng) const {
  if (model_->categorical(v)) {
    return static_cast<double>(bin + 1);
  }
  if (bin == model_->zero_bin[v]) {
    return 0.0;
  }
  const std::vector<double>& edges = model_->edges[v];
  return rng.uniform(edges[bin], edges[bin + 1]);
}

Sample Sampler::sample_initial(CounterRng& rng, std::span<const Clamp> clamps) const {
  const Network& net = model_->initial;
  Sample s;
  s.bins.assign(net.size(), 0);
  for (const std::uint32_t v : net.order) {
    const Clamp* clamp = nullptr;
    for (const Clamp& c : clamps) {
      clamp = c.variable == v ? &c : clamp;
    }
    if (clamp != nullptr) {
      s.bins[v] = clamp->bin;
      s.likelihood *= probability(v, s.bins, clamp->bin);
    } else {
      s.bins[v] = draw(net.counts_of(v, net.column(v, s.bins)), rng);
    }
  }
  s.values.resize(net.size());
  for (std::uint32_t v = 0; v < net.size(); ++v) {
    s.values[v] = dediscretize(v, s.bins[v], rng);
  }
  return s;
}

// SPEC 3.3: x holds the transition network's bins, x[0..n) the initial variables (the dynamic
// ones at t), x[n..) the dynamic ones at t + 1, drawn in topological order so that a t + 1
// parent is drawn first; then t + 1 becomes t. SPEC 3.4: a value is redrawn within its bin when
// the bin changed, or with the variable's resample rate when it did not.
void Sampler::advance(Sample& s, CounterRng& rng) const {
  const Network& net = model_->transition;
  const auto n = static_cast<std::uint32_t>(model_->initial.size());
  const std::size_t dynamics = model_->advances.size();
  std::vector<std::uint32_t> x(net.size(), 0);
  std::copy(s.bins.begin(), s.bins.end(), x.begin());
  s.dynamic.assign(dynamics, std::vector<double>(config_.duration_s, 0.0));
  for (std::size_t d = 0; d < dynamics; ++d) {
    s.dynamic[d][0] = s.values[model_->advances[d]];
  }
  for (std::uint32_t t = 1; t < config_.duration_s; ++t) {
    for (const std::uint32_t v : dynamic_order_) {
      x[v] = draw(net.counts_of(v, net.column(v, x)), rng);
    }
    for (std::size_t d = 0; d < dynamics; ++d) {
      const std::uint32_t v = model_->advances[d];
      const std::uint32_t next = x[n + d];
      const bool changed = next != x[v];
      x[v] = next;
      const double rate = model_->resample_rates[v];
      double value = s.dynamic[d][t - 1];
      if (changed || (rate > 0.0 && rng.bernoulli(rate))) {
        value = dediscretize(v, next, rng);
      }
      s.dynamic[d][t] = value;
    }
  }
}

Sample Sampler::sample(CounterRng& rng, std::span<const Clamp> clamps) const {
  Sample s = sample_initial(rng, clamps);
  advance(s, rng);
  return s;
}

double Sampler::value(const Sample& s, std::uint32_t v, std::uint32_t t) const {
  const int d = dynamic_slot_[v];
  return d < 0 ? s.values[v] : s.dynamic[static_cast<std::size_t>(d)][t];
}

}  // namespace acas::offline::llcem
