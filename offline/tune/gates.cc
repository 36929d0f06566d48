#include "offline/tune/gates.h"

#include <array>
#include <cstdlib>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace acas::offline::tune {

namespace {

using nlohmann::json;

// A limit on a measurement. The evaluation's are re-weighted to the source's own distribution
// (schemas/metrics.md); the P(NMAC) and risk-ratio gates take the upper 95 % limit, so that a
// policy passes only where the data show it does, not where one lucky count says it might.
struct LimitGate {
  const char* name;
  std::optional<double> ExportGates::*limit;
  double (*measure)(const Metrics&);  // nullptr: the action agreement
  bool is_max;
  double largest_limit;
};

double nmac_upper(const Metrics& m) {
  return m.reweighted.p[kNmac].hi;
}
double risk_ratio_upper(const Metrics& m) {
  if (!m.reweighted.risk_ratio) {
    throw std::invalid_argument(
        "gate max_risk_ratio needs an evaluation set with nominal NMACs; leave the gate out");
  }
  return m.reweighted.risk_ratio->hi;
}
double alert(const Metrics& m) {
  return m.reweighted.p[kAlert].value;
}
double reversal(const Metrics& m) {
  return m.reweighted.p[kReversal].value;
}

constexpr std::array<LimitGate, 5> kLimitGates = {{
    {"max_p_nmac", &ExportGates::max_p_nmac, nmac_upper, true, 1.0},
    {"max_risk_ratio", &ExportGates::max_risk_ratio, risk_ratio_upper, true, 1e6},
    {"max_p_alert", &ExportGates::max_p_alert, alert, true, 1.0},
    {"max_p_reversal", &ExportGates::max_p_reversal, reversal, true, 1.0},
    {"min_action_agreement", &ExportGates::min_action_agreement, nullptr, false, 1.0},
}};
constexpr const char* kStableGate = "require_stable";

std::string gate_names() {
  std::string names;
  for (const LimitGate& g : kLimitGates) {
    names += std::string(g.name) + ", ";
  }
  return names + kStableGate;
}

double measured_value(const LimitGate& gate, const GateMeasurements& m) {
  if (gate.measure == nullptr) {
    return m.action_agreement;
  }
  if (!m.metrics) {
    throw std::invalid_argument(std::string("gate ") + gate.name +
                                " needs a closed-loop evaluation: export from a study "
                                "(--study S --trial T), or leave the gate out");
  }
  return gate.measure(*m.metrics);
}

std::string cell(const json& j) {
  if (j.is_string()) {
    return j.get<std::string>();
  }
  std::ostringstream out;
  out << std::setprecision(6) << j.get<double>();
  return out.str();
}

}  // namespace

ExportGates no_gates() {
  ExportGates g;
  for (const LimitGate& gate : kLimitGates) {
    g.*gate.limit = std::nullopt;
  }
  g.require_stable = false;
  return g;
}

ExportGates gates_from_json(const json& section, const ExportGates& base) {
  ExportGates g = base;
  for (const LimitGate& gate : kLimitGates) {
    if (section.contains(gate.name)) {
      g.*gate.limit = section.at(gate.name).get<double>();
    }
  }
  if (section.contains(kStableGate)) {
    g.require_stable = section.at(kStableGate).get<bool>();
  }
  return g;
}

json to_json(const ExportGates& g) {
  json j = json::object();
  for (const LimitGate& gate : kLimitGates) {
    if (g.*gate.limit) {
      j[gate.name] = *(g.*gate.limit);
    }
  }
  j[kStableGate] = g.require_stable;
  return j;
}

void apply_gate_override(ExportGates& gates, const std::string& assignment) {
  const std::size_t eq = assignment.find('=');
  const std::string name = assignment.substr(0, eq);
  const std::string value = eq == std::string::npos ? "" : assignment.substr(eq + 1);
  const std::string where = "--gate " + assignment + ": ";
  if (name == kStableGate) {
    if (value != "true" && value != "false") {
      throw std::invalid_argument(where + "give require_stable=true or require_stable=false");
    }
    gates.require_stable = value == "true";
    return;
  }
  for (const LimitGate& gate : kLimitGates) {
    if (name != gate.name) {
      continue;
    }
    char* end = nullptr;
    const double limit = std::strtod(value.c_str(), &end);
    if (value.empty() || *end != '\0' || !(limit >= 0.0 && limit <= gate.largest_limit)) {
      throw std::invalid_argument(where + "the limit must be a number in [0, " +
                                  (gate.largest_limit == 1.0 ? "1" : "1e6") + "]");
    }
    gates.*gate.limit = limit;
    return;
  }
  throw std::invalid_argument(where + "no gate '" + name + "'; gates: " + gate_names());
}

ExportGates evaluation_gates(ExportGates gates) {
  gates.min_action_agreement.reset();
  gates.require_stable = false;
  return gates;
}

std::vector<GateResult> check_gates(const ExportGates& gates, const GateMeasurements& measured) {
  std::vector<GateResult> results;
  for (const LimitGate& gate : kLimitGates) {
    if (!(gates.*gate.limit)) {
      continue;
    }
    const double limit = *(gates.*gate.limit);
    const double value = measured_value(gate, measured);
    results.push_back({gate.name, limit, value, gate.is_max ? value <= limit : value >= limit});
  }
  if (gates.require_stable) {
    if (!measured.unstable) {
      throw std::invalid_argument(std::string("gate ") + kStableGate +
                                  " needs a trial's stability flag: export from a study");
    }
    results.push_back(
        {kStableGate, "clear", *measured.unstable ? "unstable" : "clear", !*measured.unstable});
  }
  return results;
}

bool all_passed(const std::vector<GateResult>& results) {
  for (const GateResult& r : results) {
    if (!r.passed) {
      return false;
    }
  }
  return true;
}

std::string failed_gate_names(const std::vector<GateResult>& results) {
  std::string names;
  for (const GateResult& r : results) {
    if (!r.passed) {
      names += (names.empty() ? "" : ", ") + r.name;
    }
  }
  return names;
}

std::string gate_table(const std::vector<GateResult>& results) {
  std::ostringstream out;
  out << std::left << std::setw(22) << "gate" << std::setw(14) << "limit" << std::setw(14)
      << "value"
      << "result\n";
  for (const GateResult& r : results) {
    out << std::setw(22) << r.name << std::setw(14) << cell(r.limit) << std::setw(14)
        << cell(r.value) << (r.passed ? "PASS" : "FAIL") << "\n";
  }
  return out.str();
}

json to_json(const std::vector<GateResult>& results) {
  json j = json::array();
  for (const GateResult& r : results) {
    j.push_back({{"gate", r.name},
                 {"limit", r.limit},
                 {"value", r.value},
                 {"result", r.passed ? "PASS" : "FAIL"}});
  }
  return j;
}

}  // namespace acas::offline::tune
