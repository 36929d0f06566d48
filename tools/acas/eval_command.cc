// `acas eval`: closed-loop evaluation of a model on an encounter set, through the runtime's int8
// engine and observation code (default) or the float network, beside the unequipped baseline.
#include <cstring>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "offline/common/atomic_file.h"
#include "offline/common/progress.h"
#include "offline/eval/evaluate.h"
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
  std::string model, pubkey, encounters, json_out, kernel;
  bool use_float = false;
  unsigned threads = 0;
  std::vector<double> targets, weights;
  std::size_t calibration_encounters = 500;
};

bool is_float_model(const std::vector<std::uint8_t>& bytes) {
  return bytes.size() >= 8 && std::memcmp(bytes.data(), offline::kFloatModelMagic, 8) == 0;
}

constexpr int kPolicyColumn = 48;

std::string cell(const offline::Proportion& p) {
  std::ostringstream out;
  out << std::setprecision(4) << p.value << " [" << p.lo << ", " << p.hi << "]";
  return out.str();
}

offline::Metrics fly(const std::string& label, const std::vector<offline::Encounter>& encounters,
                     const offline::PolicyFactory& policy, offline::FlyOptions options) {
  offline::Progress progress(label, encounters.size());
  options.progress = [&](std::size_t done) { progress.update(done); };
  const auto outcomes = offline::fly_encounters(encounters, policy, options);
  progress.update(encounters.size());
  progress.finish();
  return offline::summarize(encounters, outcomes);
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
  const mlp::KernelOps& kernel = choose_kernel(a.kernel);

  const std::vector<std::uint8_t> bytes = offline::read_file(a.model);
  offline::FloatMlp float_model;
  offline::QuantizedModel quantized;
  offline::PolicyFactory policy;
  nlohmann::json policy_json;
  if (is_float_model(bytes)) {
    float_model = offline::load_float_model(a.model);
    offline::check_observation_contract(static_cast<std::size_t>(float_model.input_dim()),
                                        static_cast<std::size_t>(float_model.output_dim()),
                                        float_model.observation_version(), a.model);
    policy = offline::float_policy(float_model);
    if (!a.use_float) {
      // Calibrated on what the float policy itself observes in flight.
      const Eigen::MatrixXf calibration =
          offline::collect_observations(set.encounters, policy, options, a.calibration_encounters);
      quantized = offline::quantize(float_model, calibration, {});
      policy = offline::int8_policy(quantized, kernel);
      policy_json = {{"path", "int8"},
                     {"quantized_from", a.model},
                     {"calibration_observations", calibration.cols()}};
    } else {
      policy_json = {{"path", "float"}, {"model", a.model}};
    }
  } else {
    if (a.use_float) {
      throw std::invalid_argument(a.model + ": --float needs a float model; a blob is int8");
    }
    if (a.pubkey.empty()) {
      throw std::invalid_argument(a.model + " is a blob: give its public key with --pubkey");
    }
    try {
      policy = offline::blob_policy(bytes, offline::read_public_key(a.pubkey), kernel);
    } catch (const std::runtime_error& e) {
      throw std::runtime_error(a.model + ": " + e.what());
    }
    policy_json = {{"path", "int8"}, {"blob", a.model}};
  }
  const std::string described = policy()->describe();
  policy_json["policy"] = described;

  const offline::Metrics equipped = fly("eval", set.encounters, policy, options);
  const offline::Metrics unequipped =
      fly("unequipped", set.encounters, offline::unequipped_policy(), options);
  const offline::Score score = offline::score(equipped, score_config);
  const double base = unequipped.p[offline::kNmac].value;
  const double risk_ratio = base > 0.0 ? equipped.p[offline::kNmac].value / base : 0.0;

  std::cout << std::setprecision(4) << "\n"
            << a.encounters << ": " << equipped.encounters << " encounters\n"
            << std::left << std::setw(kPolicyColumn) << "policy" << std::setw(28)
            << "P(NMAC) [95% CI]" << std::setw(28) << "P(Alert)"
            << "P(Reversal)\n"
            << std::setw(kPolicyColumn) << described << std::setw(28)
            << cell(equipped.p[offline::kNmac]) << std::setw(28)
            << cell(equipped.p[offline::kAlert]) << cell(equipped.p[offline::kReversal]) << "\n"
            << std::setw(kPolicyColumn) << "unequipped (always COC)" << std::setw(28)
            << cell(unequipped.p[offline::kNmac]) << std::setw(28)
            << cell(unequipped.p[offline::kAlert]) << cell(unequipped.p[offline::kReversal]) << "\n"
            << "risk ratio P(NMAC | equipped) / P(NMAC | unequipped) = " << risk_ratio << "\n"
            << "score V = " << score.value << " (lower is better; S terms " << score.s[0] << ", "
            << score.s[1] << ", " << score.s[2] << ")\n";

  if (!a.json_out.empty()) {
    const nlohmann::json report = {{"encounters", a.encounters},
                                   {"model", policy_json},
                                   {"kernel", mlp::to_string(kernel.id)},
                                   {"metrics", offline::to_json(equipped)},
                                   {"unequipped", offline::to_json(unequipped)},
                                   {"risk_ratio", risk_ratio},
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
  cmd->add_option("--calibration-encounters", a->calibration_encounters,
                  "Encounters whose observations calibrate the int8 quantization of a float model")
      ->check(CLI::Range(1, 1000000));
  cmd->add_option("--kernel", a->kernel, "int8 kernel (default: the fastest this CPU runs)");
  cmd->add_option("--threads", a->threads, "Threads (0: all)");
  cmd->add_option("--targets", a->targets, "Score targets P(NMAC) P(Alert) P(Reversal)")
      ->expected(3);
  cmd->add_option("--weights", a->weights, "Score weights of the three")->expected(3);
  cmd->add_option("--json", a->json_out, "Write the report as JSON here");
  cmd->callback([a] { run_eval(*a); });
}

}  // namespace acas::cli
