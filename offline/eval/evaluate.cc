#include "offline/eval/evaluate.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <stdexcept>
#include <string>

#include "offline/common/parallel.h"
#include "runtime/core/obs/observation.h"

namespace acas::offline {

namespace {

constexpr std::size_t kFeatures = obs::kFeatureCount;

// Flies encounters [begin, end) in lockstep: one batched decision per second for all that are
// still in the air.
void fly_chunk(const std::vector<Encounter>& encounters, std::size_t begin, std::size_t end,
               Policy& policy, const FlyOptions& options, std::vector<EncounterOutcome>& out,
               std::vector<ActionTrace>* traces) {
  const std::size_t n = end - begin;
  std::vector<EncounterRun> runs;
  runs.reserve(n);
  for (std::size_t i = begin; i < end; ++i) {
    runs.emplace_back(encounters[i], options.dynamics, options.nmac);
  }
  std::vector<float> observations(n * kFeatures);
  std::vector<std::uint8_t> actions(n);
  std::vector<std::size_t> active;
  active.reserve(n);
  for (;;) {
    active.clear();
    for (std::size_t k = 0; k < n; ++k) {
      if (!runs[k].done()) {
        runs[k].observe(std::span(observations).subspan(active.size() * kFeatures, kFeatures));
        active.push_back(k);
      }
    }
    if (active.empty()) {
      break;
    }
    policy.decide(std::span(observations).first(active.size() * kFeatures), active.size(), actions,
                  {});
    for (std::size_t j = 0; j < active.size(); ++j) {
      EncounterRun& run = runs[active[j]];
      const std::uint32_t t = run.state().time_s;
      record_step(out[begin + active[j]], t, fly_step(run, actions[j], options.open_loop));
      if (traces != nullptr) {
        (*traces)[begin + active[j]].push_back(actions[j]);
      }
    }
  }
  for (std::size_t k = 0; k < n; ++k) {
    finish_outcome(out[begin + k], runs[k].state());
  }
}

}  // namespace

StepResult fly_step(EncounterRun& run, std::uint8_t action, bool open_loop) {
  if (!open_loop) {
    return run.step(action);
  }
  if (action >= advisory::kActionCount) {
    throw std::invalid_argument("action " + std::to_string(action) + " is not in 0..8");
  }
  // The run flies clear of conflict; its advisory state and alert / reversal flags are then set
  // to what issuing `action` makes of the state before the step.
  RunState decided = run.state();
  const advisory::AdvisoryEvents events = decided.advisory.update(action);
  StepResult result = run.step(advisory::kClearOfConflict);
  RunState flown = run.state();
  flown.advisory = decided.advisory;
  flown.alerted = decided.alerted || events.alert;
  flown.reversed = decided.reversed || events.reversal;
  run.restore(flown);
  result.events = events;
  return result;
}

void record_step(EncounterOutcome& outcome, std::uint32_t t, const StepResult& result) {
  if (result.events.alert) {
    if (outcome.first_alert_s < 0) {
      outcome.first_alert_s = static_cast<std::int32_t>(t);
    }
    ++outcome.alert_seconds;
  }
}

void finish_outcome(EncounterOutcome& outcome, const RunState& state) {
  outcome.nmac = state.nmac;
  outcome.alert = state.alerted;
  outcome.reversal = state.reversed;
  outcome.seconds_flown = state.time_s;
  outcome.min_horizontal_ft = state.min_horizontal_ft;
  outcome.vertical_at_min_horizontal_ft = state.min_vertical_at_min_horizontal_ft;
}

std::vector<EncounterOutcome> fly_encounters(const std::vector<Encounter>& encounters,
                                             const PolicyFactory& policy, const FlyOptions& options,
                                             std::vector<ActionTrace>* traces) {
  // The workers are the parallelism here: Eigen products inside them stay on their own thread
  // (each would otherwise start an OpenMP team of its own and oversubscribe the cores).
  const int eigen_threads = Eigen::nbThreads();
  Eigen::setNbThreads(1);
  struct Restore {
    int threads;
    ~Restore() { Eigen::setNbThreads(threads); }
  } restore{eigen_threads};
  std::vector<EncounterOutcome> out(encounters.size());
  if (traces != nullptr) {
    traces->assign(encounters.size(), {});
  }
  const std::size_t chunk = policy()->max_batch();
  const std::size_t chunks = (encounters.size() + chunk - 1) / chunk;
  std::atomic<std::size_t> next{0};
  std::atomic<std::size_t> finished{0};
  std::mutex progress_mutex;
  const unsigned threads = options.threads == 0 ? default_threads() : options.threads;
  parallel_for(threads, threads, [&](std::size_t, std::size_t, unsigned worker) {
    const std::unique_ptr<Policy> p = policy();
    for (std::size_t c = next++; c < chunks; c = next++) {
      const std::size_t begin = c * chunk;
      const std::size_t end = std::min(begin + chunk, encounters.size());
      fly_chunk(encounters, begin, end, *p, options, out, traces);
      const std::size_t done = finished += end - begin;
      if (options.progress && worker == 0) {
        const std::lock_guard lock(progress_mutex);
        options.progress(done);
      }
    }
  });
  return out;
}

Eigen::MatrixXf collect_observations(const std::vector<Encounter>& encounters,
                                     const PolicyFactory& policy, const FlyOptions& options,
                                     std::size_t max_encounters) {
  const std::unique_ptr<Policy> p = policy();
  std::vector<float> all;
  std::array<float, kFeatures> o{};
  std::array<std::uint8_t, 1> action{};
  for (std::size_t i = 0; i < std::min(max_encounters, encounters.size()); ++i) {
    EncounterRun run(encounters[i], options.dynamics, options.nmac);
    while (!run.done()) {
      run.observe(o);
      all.insert(all.end(), o.begin(), o.end());
      p->decide(o, 1, action, {});
      run.step(action[0]);
    }
  }
  return Eigen::Map<const Eigen::MatrixXf>(all.data(), static_cast<Eigen::Index>(kFeatures),
                                           static_cast<Eigen::Index>(all.size() / kFeatures));
}

Proportion wilson(std::size_t count, std::size_t total) {
  Proportion p;
  p.count = count;
  if (total == 0) {
    return p;
  }
  constexpr double z = 1.959963984540054;
  const double n = static_cast<double>(total);
  const double phat = static_cast<double>(count) / n;
  const double denom = 1.0 + z * z / n;
  const double center = (phat + z * z / (2.0 * n)) / denom;
  const double half = z * std::sqrt(phat * (1.0 - phat) / n + z * z / (4.0 * n * n)) / denom;
  p.value = phat;
  // At 0 and at n the interval ends exactly at 0 and 1; rounding must not move them.
  p.lo = count == 0 ? 0.0 : std::max(0.0, center - half);
  p.hi = count == total ? 1.0 : std::min(1.0, center + half);
  return p;
}

Metrics summarize(const std::vector<Encounter>& encounters,
                  const std::vector<EncounterOutcome>& outcomes) {
  if (encounters.size() != outcomes.size()) {
    throw std::invalid_argument("summarize: encounters and outcomes differ in number");
  }
  Metrics m;
  m.encounters = outcomes.size();
  std::array<std::size_t, 3> counts{};
  std::array<double, 3> weighted{};
  double weight_sum = 0.0;
  double alert_seconds = 0.0;
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    const EncounterOutcome& o = outcomes[i];
    const double w = encounters[i].weight;
    const std::array<bool, 3> flags = {o.nmac, o.alert, o.reversal};
    for (std::size_t k = 0; k < 3; ++k) {
      counts[k] += flags[k] ? 1 : 0;
      weighted[k] += flags[k] ? w : 0.0;
    }
    weight_sum += w;
    alert_seconds += o.alert_seconds;
  }
  for (std::size_t k = 0; k < 3; ++k) {
    m.p[k] = wilson(counts[k], m.encounters);
    m.weighted[k] = weight_sum > 0.0 ? weighted[k] / weight_sum : 0.0;
  }
  m.mean_alert_seconds = m.encounters > 0 ? alert_seconds / static_cast<double>(m.encounters) : 0;
  return m;
}

void validate(const ScoreConfig& config) {
  for (std::size_t k = 0; k < 3; ++k) {
    if (!(config.targets[k] > 0.0) || !std::isfinite(config.targets[k])) {
      throw std::invalid_argument(std::string("score target of ") + kMetricNames[k] +
                                  " must be positive");
    }
    if (!(config.weights[k] >= 0.0) || !std::isfinite(config.weights[k])) {
      throw std::invalid_argument(std::string("score weight of ") + kMetricNames[k] +
                                  " must be >= 0");
    }
  }
}

Score score(const Metrics& metrics, const ScoreConfig& config) {
  validate(config);
  Score s;
  for (std::size_t k = 0; k < 3; ++k) {
    s.ratio[k] = metrics.p[k].value / config.targets[k];
    s.s[k] = s.ratio[k] * s.ratio[k] / 2.0 - 0.5;
    s.value += config.weights[k] * s.s[k];
  }
  return s;
}

nlohmann::json to_json(const Metrics& m) {
  nlohmann::json j = {{"encounters", m.encounters}, {"mean_alert_seconds", m.mean_alert_seconds}};
  for (std::size_t k = 0; k < 3; ++k) {
    j[kMetricNames[k]] = {{"value", m.p[k].value},
                          {"count", m.p[k].count},
                          {"ci95", {m.p[k].lo, m.p[k].hi}},
                          {"reweighted", m.weighted[k]}};
  }
  return j;
}

nlohmann::json to_json(const Score& s, const ScoreConfig& config) {
  nlohmann::json j = {{"value", s.value}};
  for (std::size_t k = 0; k < 3; ++k) {
    j["terms"][kMetricNames[k]] = {{"target", config.targets[k]},
                                   {"weight", config.weights[k]},
                                   {"ratio", s.ratio[k]},
                                   {"s", s.s[k]}};
  }
  return j;
}

}  // namespace acas::offline
