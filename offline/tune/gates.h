// Certification gates of an exported policy (schemas/tune.md, "Export"): limits on what the int8
// policy does on the study's evaluation set, on its agreement with the float network it was
// quantized from, and on its trial's stability. `acas export` writes a blob only when every gate
// passes; the gates and their results go into the blob's manifest.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "offline/eval/evaluate.h"

namespace acas::offline::tune {

// An absent limit is no gate. Every evaluation measurement is re-weighted to the set's source's
// own distribution (schemas/metrics.md); max_p_nmac and max_risk_ratio bound the upper 95 %
// limit. The defaults (a study config's `gates`): the upper limit of the risk ratio against the
// unequipped ownship at most 0.22, the paper's tuned DQN (2.4e-3 over its set's nominal NMAC rate,
// 544 of 50,000); alerts in at most 60 % of encounters; the quantizer's agreement floor; a stable
// trial.
struct ExportGates {
  std::optional<double> max_p_nmac;
  std::optional<double> max_risk_ratio = 0.22;
  std::optional<double> max_p_alert = 0.6;
  std::optional<double> max_p_reversal;
  std::optional<double> min_action_agreement = 0.999;
  bool require_stable = true;
};

// No gate at all (`acas export --model` unless --gate names some).
ExportGates no_gates();

// The config's `gates` section over `base`; to_json writes every gate that is set.
ExportGates gates_from_json(const nlohmann::json& section, const ExportGates& base);
nlohmann::json to_json(const ExportGates& gates);

// `--gate NAME=VALUE` (a limit, or require_stable=true|false). Throws std::invalid_argument
// naming the gates that exist.
void apply_gate_override(ExportGates& gates, const std::string& assignment);

// What the gates are checked against; a measurement left empty cannot be gated on.
struct GateMeasurements {
  std::optional<Metrics> metrics;  // the int8 policy on the evaluation set
  double action_agreement = 0.0;   // int8 vs float on the held-out inputs
  std::optional<bool> unstable;    // the trial's stability flag
};

struct GateResult {
  std::string name;
  nlohmann::json limit;  // a number, or "clear" for the stability flag
  nlohmann::json value;
  bool passed = false;
};

// The gates on the closed-loop evaluation alone (max_p_nmac, max_risk_ratio, max_p_alert,
// max_p_reversal): those a run's metrics can be checked against.
ExportGates evaluation_gates(ExportGates gates);

// One result per gate that is set, in a fixed order. Throws std::invalid_argument for a gate
// whose measurement is missing (a P(NMAC) limit without an evaluation).
std::vector<GateResult> check_gates(const ExportGates& gates, const GateMeasurements& measured);

bool all_passed(const std::vector<GateResult>& results);
// The names of the failed gates, comma separated.
std::string failed_gate_names(const std::vector<GateResult>& results);
// gate, limit, value, PASS/FAIL: an aligned table.
std::string gate_table(const std::vector<GateResult>& results);
nlohmann::json to_json(const std::vector<GateResult>& results);

}  // namespace acas::offline::tune
