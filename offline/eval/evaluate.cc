#include "offline/eval/evaluate.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <iomanip>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <string>

#include "offline/common/eigen_threads.h"
#include "offline/common/parallel.h"
#include "runtime/core/advisory/actions.h"
#include "runtime/core/lookahead/lookahead.h"
#include "runtime/core/obs/observation.h"
#include "runtime/core/threat/multi_threat.h"

namespace acas::offline {

namespace {

constexpr std::size_t kFeatures = obs::kFeatureCount;

// The advisory of each decision from its `rows` rows of Q-values, by the flight core's
// multi-threat rule (one intruder's rows now and ahead, as the flight core lays them out).
void choose_per_decision(std::span<const float> q, std::size_t decisions, std::size_t rows,
                         mlp::OutputRule rule, std::span<std::uint8_t> actions) {
  for (std::size_t d = 0; d < decisions; ++d) {
    threat::Choice choice;
    const threat::ThreatStatus status =
        threat::choose(q.subspan(d * rows * advisory::kActionCount, rows * advisory::kActionCount),
                       rows, rule, {}, choice);
    if (status != threat::ThreatStatus::kOk) {
      throw std::runtime_error(std::string("advisory choice failed: ") + threat::to_string(status));
    }
    actions[d] = choice.action;
  }
}

// Flies encounters [begin, end) in lockstep: one batched decision per second for all that are
// still in the air. With a look-ahead each encounter gives two rows, and the choice over them is
// the flight core's.
void fly_chunk(const std::vector<Encounter>& encounters, std::size_t begin, std::size_t end,
               Policy& policy, const FlyOptions& options, std::vector<EncounterOutcome>& out,
               std::vector<ActionTrace>* traces) {
  const std::size_t n = end - begin;
  const std::uint8_t horizon = policy.lookahead_s();
  const std::size_t rows = lookahead::rows_per_intruder(horizon);
  std::vector<EncounterRun> runs;
  runs.reserve(n);
  for (std::size_t i = begin; i < end; ++i) {
    runs.emplace_back(encounters[i], options.dynamics, options.nmac);
  }
  std::vector<float> observations(n * rows * kFeatures);
  std::vector<std::uint8_t> row_actions(n * rows);
  std::vector<float> q(rows > 1 ? n * rows * advisory::kActionCount : 0);
  std::vector<std::uint8_t> actions(n);
  std::vector<std::size_t> active;
  active.reserve(n);
  for (;;) {
    active.clear();
    for (std::size_t k = 0; k < n; ++k) {
      if (!runs[k].done()) {
        runs[k].observe(
            std::span(observations).subspan(active.size() * rows * kFeatures, rows * kFeatures),
            horizon);
        active.push_back(k);
      }
    }
    if (active.empty()) {
      break;
    }
    const std::size_t batch = active.size() * rows;
    if (rows == 1) {
      policy.decide(std::span(observations).first(batch * kFeatures), batch, actions, {});
    } else {
      policy.decide(std::span(observations).first(batch * kFeatures), batch, row_actions,
                    std::span(q).first(batch * advisory::kActionCount));
      choose_per_decision(q, active.size(), rows, policy.rule(), actions);
    }
    for (std::size_t j = 0; j < active.size(); ++j) {
      EncounterRun& run = runs[active[j]];
      const std::uint32_t t = run.state().time_s;
      record_step(out[begin + active[j]], t, actions[j],
                  fly_step(run, actions[j], options.open_loop));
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

namespace {

// Whether `sense` reverses `within`, the axis's sense in the current alert, which it then becomes.
bool reverses_within(std::int8_t sense, std::int8_t& within) {
  const bool flipped = sense != 0 && within != 0 && sense != within;
  within = sense != 0 ? sense : within;
  return flipped;
}

}  // namespace

void record_step(EncounterOutcome& outcome, std::uint32_t t, std::uint8_t action,
                 const StepResult& result) {
  if (!result.events.alert) {
    outcome.alert_vertical_sense = 0;
    outcome.alert_horizontal_sense = 0;
  } else {
    const bool vertical =
        reverses_within(advisory::vertical_sense(action), outcome.alert_vertical_sense);
    const bool horizontal =
        reverses_within(advisory::horizontal_sense(action), outcome.alert_horizontal_sense);
    outcome.reversal_within_alert = outcome.reversal_within_alert || vertical || horizontal;
  }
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
  // The workers are the parallelism here.
  const SingleThreadedEigen single_threaded;
  std::vector<EncounterOutcome> out(encounters.size());
  if (traces != nullptr) {
    traces->assign(encounters.size(), {});
  }
  const std::unique_ptr<Policy> probe = policy();
  const std::size_t chunk = probe->max_batch() / lookahead::rows_per_intruder(probe->lookahead_s());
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
  const Interval i = wilson_interval(static_cast<double>(count), static_cast<double>(total));
  return {count, i.value, i.lo, i.hi};
}

Metrics summarize(const std::vector<Encounter>& encounters,
                  const std::vector<EncounterOutcome>& outcomes) {
  if (encounters.size() != outcomes.size()) {
    throw std::invalid_argument("summarize: encounters and outcomes differ in number");
  }
  Metrics m;
  m.encounters = outcomes.size();
  // tallies[metric][stratum]; the within-alert reversal apart, since it is not scored
  std::array<std::array<StratumTally, 2>, 3> tallies{};
  std::array<StratumTally, 2> within{};
  double alert_seconds = 0.0;
  double weight = 0.0;
  double weight_squared = 0.0;
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    const EncounterOutcome& o = outcomes[i];
    const double w = encounters[i].weight;
    const std::size_t stratum = encounters[i].nominal_nmac ? 1 : 0;
    const std::array<bool, 3> flags = {o.nmac, o.alert, o.reversal};
    const auto count = [&](StratumTally& t, bool event) {
      ++t.encounters;
      t.weight += w;
      t.weight_squared += w * w;
      t.events += event ? 1 : 0;
      t.event_weight += event ? w : 0.0;
    };
    for (std::size_t k = 0; k < 3; ++k) {
      count(tallies[k][stratum], flags[k]);
    }
    count(within[stratum], o.reversal_within_alert);
    weight += w;
    weight_squared += w * w;
    alert_seconds += o.alert_seconds;
  }
  Reweighted& r = m.reweighted;
  for (std::size_t k = 0; k < 3; ++k) {
    std::size_t count = 0;
    for (std::size_t s = 0; s < 2; ++s) {
      count += tallies[k][s].events;
      r.strata[s].events[k] = tallies[k][s].events;
    }
    m.p[k] = wilson(count, m.encounters);
    r.p[k] = stratified_proportion(tallies[k]);
  }
  for (std::size_t s = 0; s < 2; ++s) {
    const StratumTally& t = tallies[kNmac][s];
    r.strata[s].encounters = t.encounters;
    r.strata[s].share = weight > 0.0 ? t.weight / weight : 0.0;
    r.strata[s].effective_size = effective_size(t.weight, t.weight_squared);
  }
  m.reversal_within_alert = wilson(within[0].events + within[1].events, m.encounters);
  m.reweighted_reversal_within_alert = stratified_proportion(within);
  r.effective_size = effective_size(weight, weight_squared);
  r.nominal_nmac_rate = r.strata[1].share;
  if (r.nominal_nmac_rate > 0.0) {
    // Conditional on the strata's shares, which the set fixes: the unequipped ownship's P(NMAC)
    // is the nominal stratum's share exactly, so the ratio's limits are P(NMAC)'s over it.
    const Interval& p = r.p[kNmac];
    r.risk_ratio = Interval{p.value / r.nominal_nmac_rate, p.lo / r.nominal_nmac_rate,
                            p.hi / r.nominal_nmac_rate};
  }
  m.mean_alert_seconds = m.encounters > 0 ? alert_seconds / static_cast<double>(m.encounters) : 0;
  return m;
}

namespace {

std::string interval_cell(const Interval& i) {
  std::ostringstream out;
  out << std::setprecision(4) << i.value << " [" << i.lo << ", " << i.hi << "]";
  return out.str();
}

}  // namespace

std::string reweighted_table(const std::vector<NamedMetrics>& rows) {
  constexpr int kCell = 34;
  // At least 48 wide, and wider than the longest name, so that a long description (a look-ahead's)
  // never runs into the figures.
  std::size_t longest = 46;
  for (const NamedMetrics& row : rows) {
    longest = std::max(longest, row.name.size());
  }
  const int kName = static_cast<int>(longest) + 2;
  std::ostringstream out;
  out << std::left << std::setw(kName) << "policy" << std::setw(kCell) << "P(NMAC) [95% CI]"
      << std::setw(kCell) << "P(Alert)" << std::setw(kCell) << "P(Reversal)"
      << "risk ratio\n";
  for (const NamedMetrics& row : rows) {
    const Reweighted& r = row.metrics->reweighted;
    out << std::setw(kName) << row.name;
    for (std::size_t k = 0; k < 3; ++k) {
      out << std::setw(kCell) << interval_cell(r.p[k]) + " ";
    }
    out << (r.risk_ratio ? interval_cell(*r.risk_ratio) : "- (no nominal NMAC)") << "\n";
  }
  for (const NamedMetrics& row : rows) {
    out << std::setw(kName) << row.name << "P(Reversal) within an alert (no COC between): "
        << interval_cell(row.metrics->reweighted_reversal_within_alert) << " ("
        << row.metrics->reversal_within_alert.count << " encounters)\n";
  }
  for (const NamedMetrics& row : rows) {
    const Reweighted& r = row.metrics->reweighted;
    out << row.name << ": events without / with a nominal NMAC:";
    for (std::size_t k = 0; k < 3; ++k) {
      out << (k == 0 ? " " : ", ") << kMetricNames[k] << " " << r.strata[0].events[k] << " / "
          << r.strata[1].events[k];
    }
    out << "\n";
  }
  const Reweighted& r = rows.front().metrics->reweighted;
  out << std::setprecision(6) << "strata: " << r.strata[0].encounters << " + "
      << r.strata[1].encounters << " encounters, natural shares " << r.strata[0].share << " / "
      << r.strata[1].share << " (the nominal NMAC rate), effective sizes " << std::setprecision(1)
      << std::fixed << r.strata[0].effective_size << " / " << r.strata[1].effective_size
      << ", whole set " << r.effective_size << "\n";
  return out.str();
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
    s.ratio[k] = metrics.reweighted.p[k].value / config.targets[k];
    s.s[k] = s.ratio[k] * s.ratio[k] / 2.0 - 0.5;
    s.value += config.weights[k] * s.s[k];
  }
  return s;
}

namespace {

nlohmann::json interval_json(const Interval& i) {
  return {{"value", i.value}, {"ci95", {i.lo, i.hi}}};
}

Interval interval_from_json(const nlohmann::json& j) {
  return {j.at("value").get<double>(), j.at("ci95").at(0).get<double>(),
          j.at("ci95").at(1).get<double>()};
}

}  // namespace

nlohmann::json to_json(const Metrics& m) {
  nlohmann::json j = {{"encounters", m.encounters}, {"mean_alert_seconds", m.mean_alert_seconds}};
  for (std::size_t k = 0; k < 3; ++k) {
    j[kMetricNames[k]] = {
        {"value", m.p[k].value}, {"count", m.p[k].count}, {"ci95", {m.p[k].lo, m.p[k].hi}}};
  }
  const Proportion& w = m.reversal_within_alert;
  j["p_reversal_within_alert"] = {{"value", w.value}, {"count", w.count}, {"ci95", {w.lo, w.hi}}};
  const Reweighted& r = m.reweighted;
  nlohmann::json rw = {
      {"method", kReweightedMethod},
      {"p_reversal_within_alert", interval_json(m.reweighted_reversal_within_alert)},
      {"effective_size", r.effective_size},
      {"nominal_nmac_rate", r.nominal_nmac_rate},
      {"risk_ratio", r.risk_ratio ? interval_json(*r.risk_ratio) : nullptr},
      {"strata", nlohmann::json::array()}};
  for (std::size_t k = 0; k < 3; ++k) {
    rw[kMetricNames[k]] = interval_json(r.p[k]);
  }
  for (std::size_t s = 0; s < 2; ++s) {
    nlohmann::json stratum = {{"nominal_nmac", s == 1},
                              {"encounters", r.strata[s].encounters},
                              {"share", r.strata[s].share},
                              {"effective_size", r.strata[s].effective_size}};
    for (std::size_t k = 0; k < 3; ++k) {
      stratum["events"][kMetricNames[k]] = r.strata[s].events[k];
    }
    rw["strata"].push_back(stratum);
  }
  j["reweighted"] = rw;
  return j;
}

Metrics metrics_from_json(const nlohmann::json& j) {
  Metrics m;
  m.encounters = j.at("encounters").get<std::size_t>();
  m.mean_alert_seconds = j.at("mean_alert_seconds").get<double>();
  for (std::size_t k = 0; k < 3; ++k) {
    const nlohmann::json& p = j.at(kMetricNames[k]);
    m.p[k] = {p.at("count").get<std::size_t>(), p.at("value").get<double>(),
              p.at("ci95").at(0).get<double>(), p.at("ci95").at(1).get<double>()};
  }
  const nlohmann::json& w = j.at("p_reversal_within_alert");
  m.reversal_within_alert = {w.at("count").get<std::size_t>(), w.at("value").get<double>(),
                             w.at("ci95").at(0).get<double>(), w.at("ci95").at(1).get<double>()};
  const nlohmann::json& rw = j.at("reweighted");
  m.reweighted_reversal_within_alert = interval_from_json(rw.at("p_reversal_within_alert"));
  Reweighted& r = m.reweighted;
  for (std::size_t k = 0; k < 3; ++k) {
    r.p[k] = interval_from_json(rw.at(kMetricNames[k]));
  }
  if (!rw.at("risk_ratio").is_null()) {
    r.risk_ratio = interval_from_json(rw.at("risk_ratio"));
  }
  r.effective_size = rw.at("effective_size").get<double>();
  r.nominal_nmac_rate = rw.at("nominal_nmac_rate").get<double>();
  for (std::size_t s = 0; s < 2; ++s) {
    const nlohmann::json& stratum = rw.at("strata").at(s);
    r.strata[s].encounters = stratum.at("encounters").get<std::size_t>();
    r.strata[s].share = stratum.at("share").get<double>();
    r.strata[s].effective_size = stratum.at("effective_size").get<double>();
    for (std::size_t k = 0; k < 3; ++k) {
      r.strata[s].events[k] = stratum.at("events").at(kMetricNames[k]).get<std::size_t>();
    }
  }
  return m;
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
