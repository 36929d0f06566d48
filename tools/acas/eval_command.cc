// `acas eval`: closed-loop evaluation of a model on an encounter set, through the runtime's int8
// engine and observation code (default) or the float network, beside the unequipped baseline.
// --open-loop and --trace give the offline side of the flight computer's CAN tests (acas stream).
#include <algorithm>
#include <cstring>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "offline/common/atomic_file.h"
#include "offline/common/progress.h"
#include "offline/eval/evaluate.h"
#include "offline/eval/trace.h"
#include "offline/export/signing_key.h"
#include "offline/model/float_model_file.h"
#include "offline/quantize/quantize.h"
#include "offline/sim/config_json.h"
#include "offline/sim/encounter_file.h"
#include "tools/acas/cli_support.h"
#include "tools/acas/commands.h"

namespace acas::cli {
namespace {

struct EvalArgs {
  std::string model, pubkey, encounters, json_out, kernel, trace_out;
  bool use_float = false;
  bool open_loop = false;
  unsigned threads = 0;
  int lookahead_s = -1;
  std::vector<double> targets, weights;
  std::string calibration_set;  // empty: the evaluated set
  std::size_t calibration_encounters = 250;
};

constexpr int kPolicyColumn = 48;

std::string cell(const offline::Proportion& p) {
  std::ostringstream out;
  out << std::setprecision(4) << p.value << " [" << p.lo << ", " << p.hi << "]";
  return out.str();
}

offline::Metrics fly(const std::string& label, const std::vector<offline::Encounter>& encounters,
                     const offline::PolicyFactory& policy, offline::FlyOptions options,
                     std::vector<offline::ActionTrace>* traces = nullptr) {
  offline::Progress progress(label, encounters.size());
  options.progress = [&](std::size_t done) { progress.update(done); };
  const auto outcomes = offline::fly_encounters(encounters, policy, options, traces);
  progress.update(encounters.size());
  progress.finish();
  return offline::summarize(encounters, outcomes);
}

bool has_likelihood_weights(const std::vector<offline::Encounter>& encounters) {
  return std::any_of(encounters.begin(), encounters.end(),
                     [](const offline::Encounter& e) { return e.weight != 1.0; });
}

void run_eval(const EvalArgs& a) {
  offline::ScoreConfig score_config;
  if (!a.targets.empty()) {
    std::copy(a.targets.begin(), a.targets.end(), score_config.targets.begin());
  }
  if (!a.weights.empty()) {
    std::copy(a.weights.begin(), a.weights.end(), score_config.weights.begin());
  }
  offline::validate(score_config);

  const offline::EncounterSet set = offline::load_encounter_set(a.encounters);
  offline::FlyOptions options;
  options.dynamics = offline::generation_dynamics(set);
  options.threads = a.threads;
  options.open_loop = a.open_loop;
  const std::string calibration_name = a.calibration_set.empty() ? a.encounters : a.calibration_set;
  const offline::EncounterSet calibration_set =
      a.calibration_set.empty() ? offline::EncounterSet{}
                                : offline::load_encounter_set(a.calibration_set);
  offline::FlyOptions calibration_options = options;
  if (!a.calibration_set.empty()) {
    calibration_options.dynamics = offline::generation_dynamics(calibration_set);
  }
  const std::unique_ptr<LoadedPolicy> loaded =
      load_policy({.model = a.model,
                   .pubkey = a.pubkey,
                   .kernel = a.kernel,
                   .calibration_name = calibration_name,
                   .float_model_as_float = a.use_float,
                   .lookahead_s = a.lookahead_s},
                  a.calibration_set.empty() ? set.encounters : calibration_set.encounters,
                  calibration_options, a.calibration_encounters);
  if (loaded->description.contains("quantization")) {
    const nlohmann::json& q = loaded->description["quantization"];
    std::cout << "quantized as acas export does: " << q["precision"].get<std::string>()
              << " (asked " << q["precision_asked"].get<std::string>() << "), activation "
              << q["activation"].get<std::string>() << ", calibrated on "
              << q["calibration"]["count"] << " observations flying " << q["calibration"]["flown"]
              << " encounters of " << calibration_name << "; same action as float on "
              << 100.0 * q["action_agreement"].get<double>() << " % of " << q["check"]["count"]
              << " held-out observations\n";
  }
  if (a.use_float && loaded->description["path"] != "float") {
    throw std::invalid_argument(a.model + ": --float needs a float model; a blob is int8");
  }
  const offline::PolicyFactory& policy = loaded->policy;
  nlohmann::json policy_json = loaded->description;
  const std::string described = policy_json["policy"];
  const int column = std::max(kPolicyColumn, static_cast<int>(described.size()) + 2);

  std::vector<offline::ActionTrace> traces;
  const offline::Metrics equipped =
      fly("eval", set.encounters, policy, options, a.trace_out.empty() ? nullptr : &traces);
  const offline::Metrics unequipped =
      fly("unequipped", set.encounters, offline::unequipped_policy(), options);
  const offline::Score score = offline::score(equipped, score_config);

  std::cout << std::setprecision(4) << "\n"
            << a.encounters << ": " << equipped.encounters << " encounters"
            << (a.open_loop ? ", open loop (advisories not flown)" : "") << "\n"
            << std::left << std::setw(column) << "policy" << std::setw(28) << "P(NMAC) [95% CI]"
            << std::setw(28) << "P(Alert)"
            << "P(Reversal)\n"
            << std::setw(column) << described << std::setw(28) << cell(equipped.p[offline::kNmac])
            << std::setw(28) << cell(equipped.p[offline::kAlert])
            << cell(equipped.p[offline::kReversal]) << "\n"
            << std::setw(column) << "unequipped (always COC)" << std::setw(28)
            << cell(unequipped.p[offline::kNmac]) << std::setw(28)
            << cell(unequipped.p[offline::kAlert]) << cell(unequipped.p[offline::kReversal])
            << "\n";
  std::cout << "\nre-weighted to the source's own distribution (schemas/metrics.md)"
            << (has_likelihood_weights(set.encounters) ? "" : "; this set's weights are all 1")
            << ":\n"
            << offline::reweighted_table(
                   {{described, &equipped}, {"unequipped (always COC)", &unequipped}});
  std::cout << "score V = " << score.value << " (lower is better; re-weighted; S terms "
            << score.s[0] << ", " << score.s[1] << ", " << score.s[2] << ")\n";

  if (!a.trace_out.empty()) {
    offline::write_file_atomically(a.trace_out, offline::trace_csv(set.encounters, traces));
    std::cout << "wrote " << a.trace_out << "\n";
  }
  if (!a.json_out.empty()) {
    const nlohmann::json report = {{"encounters", a.encounters},
                                   {"loop", a.open_loop ? "open" : "closed"},
                                   {"model", policy_json},
                                   {"metrics", offline::to_json(equipped)},
                                   {"unequipped", offline::to_json(unequipped)},
                                   {"score", offline::to_json(score, score_config)},
                                   {"created_utc", utc_now()}};
    offline::write_file_atomically(a.json_out, report.dump(2) + "\n");
    std::cout << "wrote " << a.json_out << "\n";
  }
}

}  // namespace

void add_eval_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "eval", "Closed-loop P(NMAC), P(Alert), P(Reversal) of a model on an encounter set");
  auto a = std::make_shared<EvalArgs>();
  cmd->add_option("--model", a->model, "Float model (.fmlp) or signed blob")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--pubkey", a->pubkey, "Public key of a blob (PREFIX.pub)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--encounters", a->encounters, "Encounter set file")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_flag("--float", a->use_float,
                "Fly the float network instead of the int8 runtime engine (float models only)");
  cmd->add_option("--calibration-set", a->calibration_set,
                  "A float model is quantized as acas export --calibration-encounters FILE does, "
                  "on this set (default: the evaluated set)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--calibration-encounters", a->calibration_encounters,
                  "Encounters flown per half of the calibration set (export: "
                  "--calibration-random / 40)")
      ->check(CLI::Range(1, 1000000));
  cmd->add_option("--kernel", a->kernel, "int8 kernel (default: the fastest this CPU runs)");
  cmd->add_option("--lookahead", a->lookahead_s,
                  "Look-ahead horizon, s, a float model flies with (0: none, the default); a blob "
                  "flies with its own (acas export --lookahead)");
  cmd->add_option("--threads", a->threads, "Threads (0: all)");
  cmd->add_option("--targets", a->targets, "Score targets P(NMAC) P(Alert) P(Reversal)")
      ->expected(3);
  cmd->add_option("--weights", a->weights, "Score weights of the three")->expected(3);
  cmd->add_option("--json", a->json_out, "Write the report as JSON here");
  cmd->add_flag("--open-loop", a->open_loop,
                "Decide advisories and feed them back into the observation, but fly the ownship's "
                "own commands (the counterpart of `acas stream` without --closed-loop)");
  cmd->add_option("--trace", a->trace_out,
                  "Write every cycle's advisory as CSV (encounter,t,action,advisory), the format "
                  "of `acas stream --trace`");
  cmd->callback([a] { run_eval(*a); });
}

}  // namespace acas::cli
