// Closed-loop evaluation of a policy on an encounter set: every encounter flown through the
// flight code's observation and advisory state, batched across encounters, on several threads;
// then the DESIGN.md metrics with 95 % confidence intervals and the paper's score. Open loop and
// the per-cycle advisory trace are the offline side of the flight computer's end-to-end tests
// (tools/stream): the same encounters over CAN must give the same advisories.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "offline/eval/policy.h"
#include "offline/eval/stratified_estimate.h"
#include "offline/sim/closed_loop.h"
#include "offline/sim/encounter.h"

namespace acas::offline {

struct EncounterOutcome {
  bool nmac = false;
  bool alert = false;
  bool reversal =
      false;  // schemas/reward.md: a sense opposite to the axis's last, COC between or not
  // The within-alert variant: a sense opposite to one issued earlier in the same alert, with no
  // COC between them (TCAS's "reversal RA"; schemas/metrics.md).
  bool reversal_within_alert = false;
  std::int8_t alert_vertical_sense = 0;  // senses of the current alert so far (0: none yet)
  std::int8_t alert_horizontal_sense = 0;
  std::uint32_t seconds_flown = 0;
  std::int32_t first_alert_s = -1;  // -1: never alerted
  std::uint32_t alert_seconds = 0;  // cycles with an alert
  double min_horizontal_ft = 0.0;
  double vertical_at_min_horizontal_ft = 0.0;
};

struct FlyOptions {
  DynamicsConfig dynamics;
  NmacConfig nmac;
  unsigned threads = 0;  // 0: all hardware threads
  // Open loop: each advisory is decided and fed back into the next observation (the advisory
  // state, as on the flight computer) but not flown: the ownship keeps to its own commands.
  bool open_loop = false;
  // Called now and then from one thread with the number of encounters finished.
  std::function<void(std::size_t)> progress;
};

// The advisory of every cycle of one encounter: actions[t] was issued at t s.
using ActionTrace = std::vector<std::uint8_t>;

// Outcomes in the order of `encounters`. The same for any thread count: encounters are flown in
// fixed chunks (of the policy's max batch), and each chunk's decisions depend only on it. With
// `traces`, it is resized to one trace per encounter and receives every advisory issued.
std::vector<EncounterOutcome> fly_encounters(const std::vector<Encounter>& encounters,
                                             const PolicyFactory& policy, const FlyOptions& options,
                                             std::vector<ActionTrace>* traces = nullptr);

// One decided advisory applied to a run: closed loop, EncounterRun::step; open loop, the advisory
// state takes it and its events count, while the ownship flies as with clear of conflict. The
// evaluator and the track streamer both advance encounters through this and the two below, so
// that the same advisories make the same outcomes.
StepResult fly_step(EncounterRun& run, std::uint8_t action, bool open_loop);
// Counts the advisory `action` issued at `t` s, with the events it made, into the outcome.
void record_step(EncounterOutcome& outcome, std::uint32_t t, std::uint8_t action,
                 const StepResult& result);
// Fills what the run's final state decides (NMAC, alert, reversal, separations, time flown).
void finish_outcome(EncounterOutcome& outcome, const RunState& state);

// Observations the policy meets when it flies the first `max_encounters` encounters (features x
// count): calibration data for post-training quantization that looks like flight, not like
// uniform noise over the input ranges.
Eigen::MatrixXf collect_observations(const std::vector<Encounter>& encounters,
                                     const PolicyFactory& policy, const FlyOptions& options,
                                     std::size_t max_encounters);

// A share with its 95 % Wilson score interval.
struct Proportion {
  std::size_t count = 0;
  double value = 0.0;
  double lo = 0.0;
  double hi = 0.0;
};
Proportion wilson(std::size_t count, std::size_t total);

enum MetricIndex : std::uint8_t { kNmac = 0, kAlert = 1, kReversal = 2 };
inline constexpr std::array<const char*, 3> kMetricNames = {"p_nmac", "p_alert", "p_reversal"};

// One of a set's two strata (schemas/metrics.md): encounters without, then with, a nominal NMAC.
struct StratumSummary {
  std::size_t encounters = 0;
  double share = 0.0;           // of the total likelihood weight: the stratum's natural share
  double effective_size = 0.0;  // Kish, of its likelihood weights
  std::array<std::size_t, 3> events{};
};

// The metrics under the set's source's own distribution, with 95 % intervals (schemas/metrics.md):
// what the paper's targets and the gates compare against.
inline constexpr const char* kReweightedMethod =
    "stratified, Wilson at Kish size per stratum, MOVER";
struct Reweighted {
  std::array<Interval, 3> p;
  // P(NMAC) over the set's nominal NMAC rate, the unequipped ownship's P(NMAC) under the same
  // weights; absent for a set without nominal NMACs.
  std::optional<Interval> risk_ratio;
  double nominal_nmac_rate = 0.0;
  double effective_size = 0.0;  // Kish, whole set
  std::array<StratumSummary, 2> strata;
};

struct Metrics {
  std::size_t encounters = 0;
  std::array<Proportion, 3> p;  // on the set as it is (stratified sets: stratified)
  Reweighted reweighted;
  // P(Reversal) within an alert (EncounterOutcome::reversal_within_alert), as the set is and
  // re-weighted: reported beside P(Reversal), never scored or gated.
  Proportion reversal_within_alert;
  Interval reweighted_reversal_within_alert;
  double mean_alert_seconds = 0.0;
};
Metrics summarize(const std::vector<Encounter>& encounters,
                  const std::vector<EncounterOutcome>& outcomes);

// The re-weighted metrics of each named row with their intervals and risk ratio, then the event
// counts of each stratum behind them and the effective sample size: what `acas eval` prints.
struct NamedMetrics {
  std::string name;
  const Metrics* metrics;
};
std::string reweighted_table(const std::vector<NamedMetrics>& rows);

// DESIGN.md "Score": R = M / M_target, S = R^2 / 2 - 1/2, V = sum of W * S; lower is better. M
// are the re-weighted metrics: the targets are rates under the source's own distribution.
struct ScoreConfig {
  std::array<double, 3> targets = {9.8268e-4, 0.1946, 0.00290};
  std::array<double, 3> weights = {0.05, 0.80, 0.15};
};
void validate(const ScoreConfig& config);  // throws std::invalid_argument

struct Score {
  std::array<double, 3> ratio{};
  std::array<double, 3> s{};
  double value = 0.0;
};
Score score(const Metrics& metrics, const ScoreConfig& config);

nlohmann::json to_json(const Metrics& metrics);
// The inverse of to_json(Metrics); throws nlohmann::json::exception on a malformed object.
Metrics metrics_from_json(const nlohmann::json& j);
nlohmann::json to_json(const Score& score, const ScoreConfig& config);

}  // namespace acas::offline
