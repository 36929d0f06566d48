// `acas export`: a float model, or the network a reward-tuning study trained for one trial,
// quantized to int8 and written as a signed blob. From a study the blob is certified first: the
// int8 policy flies the study's evaluation set through the runtime engine and every gate of the
// study config must pass, or nothing is written (schemas/tune.md, "Export").
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "offline/common/atomic_file.h"
#include "offline/common/csv_rows.h"
#include "offline/common/provenance_path.h"
#include "offline/export/exporter.h"
#include "offline/model/float_model_file.h"
#include "offline/quantize/compare.h"
#include "offline/sim/config_json.h"
#include "offline/sim/encounter_file.h"
#include "runtime/core/blob/blob_format.h"
#include "runtime/core/blob/blob_loader.h"
#include "runtime/core/lookahead/lookahead.h"
#include "tools/acas/blob_proof.h"
#include "tools/acas/cli_support.h"
#include "tools/acas/commands.h"
#ifdef ACAS_HAVE_TUNE
#include "offline/tune/gates.h"
#include "offline/tune/study.h"
#include "offline/tune/study_task.h"
#include "offline/tune/trial_export.h"
#endif

namespace acas::cli {
namespace {

struct ExportArgs {
  std::string model, key, output, calibration_csv, calibration_encounters,
      activation = "search", kernel, precision = "auto";
  std::size_t calibration_random = 10000;
  std::size_t check_random = 10000;
  std::size_t golden = 8;
  std::uint64_t seed = 1;
  double percentile = 99.99;
  unsigned lookahead_s = 0;  // the blob's look-ahead horizon (runtime/core/lookahead)
  // From a study: the trial, a seed index (-1: the one the study counts), gate overrides.
  std::string study;
  std::int64_t trial = 0;
  int seed_index = -1;
  std::vector<std::string> gates;
  // VNN-LIB properties the blob's integer network must not violate, in network or physical units.
  std::vector<std::string> properties, physical_properties, state_properties;
  double property_timeout = 60.0;
};

#ifdef ACAS_HAVE_TUNE
namespace tune = offline::tune;
#endif

Eigen::MatrixXf csv_matrix(const std::string& path, Eigen::Index inputs) {
  const offline::CsvRows rows = offline::read_csv_rows(path, static_cast<std::size_t>(inputs));
  return Eigen::Map<const Eigen::MatrixXf>(rows.values.data(), inputs,
                                           static_cast<Eigen::Index>(rows.rows()));
}

offline::ExportSettings export_settings(const ExportArgs& a, const mlp::KernelOps& kernel,
                                        nlohmann::json provenance) {
  offline::ExportSettings settings;
  settings.activation = a.activation;
  settings.percentile = a.percentile;
  settings.precision = a.precision;
  settings.golden = a.golden;
  settings.kernel = &kernel;
  settings.lookahead_s = static_cast<std::uint8_t>(a.lookahead_s);
  settings.provenance = std::move(provenance);
  return settings;
}

// Fails before any work when the blob could not be written at the end.
void check_output_directory(const std::string& output) {
  const std::filesystem::path dir = std::filesystem::absolute(output).parent_path();
  if (!std::filesystem::is_directory(dir)) {
    throw std::invalid_argument(output + ": directory " + dir.string() +
                                " does not exist; create it or name another output");
  }
}

void write_blob_file(const std::string& output, const offline::ExportResult& result,
                     const offline::Calibration& calibration, const offline::SigningKey& key) {
  offline::write_file_atomically(output, std::as_bytes(std::span(result.blob)));
  print_export_report(output, result, calibration, key);
}

bool has_property_gates(const ExportArgs& a) {
  return !a.properties.empty() || !a.physical_properties.empty() || !a.state_properties.empty();
}

// The property gates, decided on the integer network of the blob as sealed: a violated property
// ends the export; the record of all of them goes into the manifest of the blob then written.
void prove_property_gates(const ExportArgs& a, const offline::ExportResult& sealed,
                          const offline::SigningKey& key, const mlp::KernelOps& kernel,
                          offline::ExportSettings& settings) {
  std::vector<PropertyFile> files;
  for (const std::string& p : a.properties) {
    files.push_back({p, PropertyUnits::kNetwork});
  }
  for (const std::string& p : a.physical_properties) {
    files.push_back({p, PropertyUnits::kPhysical});
  }
  for (const std::string& p : a.state_properties) {
    files.push_back({p, PropertyUnits::kState});
  }
  BlobUnderProof blob = open_for_proof(sealed.blob, key.public_key, kernel, a.output);
  settings.provenance["properties"] =
      enforce_property_gates(blob, files, a.property_timeout, a.output);
}

#ifdef ACAS_HAVE_TUNE
// Prints the gates; any failure ends the export before a byte is written.
void enforce_gates(const std::vector<tune::GateResult>& results, const std::string& output) {
  if (results.empty()) {
    return;
  }
  std::cout << tune::gate_table(results) << std::flush;
  if (!tune::all_passed(results)) {
    throw std::runtime_error("certification failed, gate(s) " + tune::failed_gate_names(results) +
                             ": no blob written (" + output +
                             " untouched); export a better network or change the limits (--gate "
                             "NAME=VALUE, or the study config's `gates`)");
  }
}

tune::ExportGates gates_with_overrides(tune::ExportGates gates, const ExportArgs& a) {
  for (const std::string& g : a.gates) {
    tune::apply_gate_override(gates, g);
  }
  return gates;
}
#endif

void run_export(const ExportArgs& a) {
#ifdef ACAS_HAVE_TUNE
  const tune::ExportGates gates = gates_with_overrides(tune::no_gates(), a);
#endif
  check_output_directory(a.output);
  const std::vector<std::uint8_t> model_bytes = offline::read_file(a.model);
  const offline::FloatMlp model = offline::load_float_model(a.model);
  const offline::SigningKey key = offline::read_signing_key(a.key);
  const mlp::KernelOps& kernel = choose_kernel(a.kernel);

  // Calibration and check inputs: the observations a trained policy meets in flight, a CSV, or
  // uniform over the input ranges; the check inputs are never the calibration inputs.
  offline::Calibration calibration;
  if (!a.calibration_encounters.empty()) {
    const offline::EncounterSet set = offline::load_encounter_set(a.calibration_encounters);
    calibration = offline::in_flight_calibration(
        model, set.encounters, std::max<std::size_t>(1, a.calibration_random / 40),
        offline::generation_dynamics(set), offline::provenance_path(a.calibration_encounters));
    const nlohmann::json reference = file_reference(a.calibration_encounters);
    calibration.inputs_source["sha256"] = reference.at("sha256");
    calibration.check_source["sha256"] = reference.at("sha256");
  } else if (!a.calibration_csv.empty()) {
    calibration.inputs = csv_matrix(a.calibration_csv, model.input_dim());
    calibration.inputs_source = {{"kind", "csv"}, {"count", calibration.inputs.cols()}};
    calibration.inputs_source.update(file_reference(a.calibration_csv));
  } else {
    calibration.inputs = offline::random_inputs(model.input(), a.calibration_random, a.seed);
    calibration.inputs_source = {
        {"kind", "uniform in-range"}, {"count", a.calibration_random}, {"seed", a.seed}};
  }
  if (calibration.check.cols() == 0) {
    calibration.check = offline::random_inputs(model.input(), a.check_random, a.seed + 1);
    calibration.check_source = {
        {"kind", "uniform in-range"}, {"count", a.check_random}, {"seed", a.seed + 1}};
  }
  offline::ExportSettings settings =
      export_settings(a, kernel,
                      provenance({{"float_model", offline::provenance_path(a.model)},
                                  {"sha256", hex(blob::sha256(model_bytes))}}));
  const offline::PreparedExport prepared = offline::prepare_export(model, calibration, settings);
#ifdef ACAS_HAVE_TUNE
  const std::vector<tune::GateResult> results =
      tune::check_gates(gates, {std::nullopt, prepared.report.agreement_rate, std::nullopt});
  enforce_gates(results, a.output);
  if (!results.empty()) {
    settings.provenance["gates"] = tune::to_json(results);
  }
#endif
  if (has_property_gates(a)) {
    prove_property_gates(a, offline::seal_export(model, prepared, calibration, key, settings), key,
                         kernel, settings);
  }
  write_blob_file(a.output, offline::seal_export(model, prepared, calibration, key, settings),
                  calibration, key);
}

#ifdef ACAS_HAVE_TUNE
void print_int8_metrics(const offline::Metrics& m, const tune::TrialModel& trial) {
  const offline::Metrics study = offline::metrics_from_json(trial.run.metrics);
  std::cout << "the blob on " << m.encounters << " encounters, re-weighted (schemas/metrics.md):\n"
            << offline::reweighted_table({{"blob", &m}});
  const bool same = offline::to_json(m) == trial.run.metrics;
  if (same) {
    std::cout << "the same as the study recorded for this seed\n";
  } else {
    const offline::Reweighted& r = study.reweighted;
    std::cout << std::setprecision(5) << "the study recorded p_nmac " << r.p[offline::kNmac].value
              << ", p_alert " << r.p[offline::kAlert].value << ", p_reversal "
              << r.p[offline::kReversal].value << " for this seed\n";
  }
}

// The trial's network, calibrated as its run was, exported, and flown as the flight computer
// loads the blob; the gates then decide whether that blob is written, with its provenance.
void run_study_export(const ExportArgs& a) {
  check_output_directory(a.output);
  const tune::StudyStore store = tune::StudyStore::open(a.study);
  const tune::StudyConfig config = tune::load_study_config(store);
  const tune::ExportGates gates = gates_with_overrides(config.gates, a);
  const tune::TrialModel m = tune::load_trial_model(
      store, a.trial, a.seed_index >= 0 ? std::optional<int>(a.seed_index) : std::nullopt);
  const offline::SigningKey key = offline::read_signing_key(a.key);
  const mlp::KernelOps& kernel = choose_kernel(a.kernel);
  const nlohmann::json& evaluation = m.spec.at("evaluation");
  std::cout << "trial " << m.trial.id << " seed " << m.run.seed_index
            << (m.counted ? " (the seed the study counts)" : " (not the counted seed)") << ": "
            << m.model_path.string() << "\n";

  const offline::Calibration calibration = tune::run_calibration(m.model, m.training, evaluation);
  offline::ExportSettings settings =
      export_settings(a, kernel,
                      provenance({{"study", offline::provenance_path(a.study)},
                                  {"trial", m.trial.id},
                                  {"seed_index", m.run.seed_index},
                                  {"float_model", offline::provenance_path(m.model_path)},
                                  {"sha256", m.model_sha256}}));
  settings.lookahead_s = tune::sealed_lookahead_s(store, m, a.lookahead_s);
  // One quantization; the network is sealed once to be flown as the flight computer loads it and
  // once more, after the gates, with the provenance that records them.
  const offline::PreparedExport prepared = offline::prepare_export(m.model, calibration, settings);
  const offline::ExportResult flown =
      offline::seal_export(m.model, prepared, calibration, key, settings);
  const offline::Metrics metrics = tune::fly_run_evaluation(
      offline::blob_policy(flown.blob, key.public_key, kernel), evaluation, 0);
  print_int8_metrics(metrics, m);
  const std::vector<tune::GateResult> results =
      tune::check_gates(gates, {metrics, prepared.report.agreement_rate, m.trial.unstable});
  enforce_gates(results, a.output);
  if (has_property_gates(a)) {
    prove_property_gates(a, flown, key, kernel, settings);
  }

  nlohmann::json p = tune::trial_provenance(store, m);
  p["int8_evaluation"] = {
      {"kernel", mlp::to_string(kernel.id)},
      {"through", "the signed blob, verified and armed by the runtime loader"},
      {"metrics", offline::to_json(metrics)},
      {"score", offline::to_json(offline::score(metrics, config.score), config.score)}};
  p["gates"] = tune::to_json(results);
  p["toolchain"] = settings.provenance.at("toolchain");
  p["created_utc"] = settings.provenance.at("created_utc");
  settings.provenance["provenance"] = p;
  write_blob_file(a.output, offline::seal_export(m.model, prepared, calibration, key, settings),
                  calibration, key);
}
#endif

}  // namespace

void add_export_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "export", "Quantize a float model (int8 or int16) and write a signed weight blob");
  auto a = std::make_shared<ExportArgs>();
  auto* model = cmd->add_option("--model", a->model, "Float model file")->check(CLI::ExistingFile);
  cmd->add_option("--key", a->key, "Secret signing key (PREFIX.key from acas keygen)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", a->output, "Blob file to write")->required();
  auto* csv = cmd->add_option("--calibration", a->calibration_csv,
                              "CSV of calibration inputs, one column per input")
                  ->check(CLI::ExistingFile);
  [[maybe_unused]] auto* calibration_encounters =
      cmd->add_option("--calibration-encounters", a->calibration_encounters,
                      "Encounter set: calibrate on the observations the float policy meets flying "
                      "its first half, check on its second half")
          ->excludes(csv)
          ->check(CLI::ExistingFile);
  [[maybe_unused]] auto* calibration_random =
      cmd->add_option("--calibration-random", a->calibration_random,
                      "Without --calibration: this many uniform in-range inputs (with "
                      "--calibration-encounters: 1/40 of it is the encounters flown per half)")
          ->excludes(csv)
          ->check(CLI::Range(1, 10000000));
  cmd->add_option("--check-random", a->check_random,
                  "Held-out uniform in-range inputs for the int8-vs-float report")
      ->check(CLI::Range(1, 10000000));
  cmd->add_option("--seed", a->seed, "Seed of the random calibration and check inputs");
  cmd->add_option("--golden", a->golden, "Golden vectors stored in the blob (1-16)")
      ->check(CLI::Range(1, static_cast<int>(config::kMaxGoldenVectors)));
  cmd->add_option(
      "--activation", a->activation,
      "Activation calibration: search (default: best of a validated grid), max or percentile");
  cmd->add_option("--percentile", a->percentile, "Percentile for --activation percentile")
      ->check(CLI::Range(50.0, 100.0));
  cmd->add_option("--precision", a->precision,
                  "auto (default: int8 where it agrees with the float network on 99.95 % of the "
                  "quantizer's validation inputs, else int16), int8 or int16")
      ->check(CLI::IsMember({"auto", "int8", "int16"}));
  cmd->add_option("--kernel", a->kernel, "Kernel for the report (default: fastest)");
  cmd->add_option("--lookahead", a->lookahead_s,
                  "Look-ahead horizon, s, the blob flies with: the network also judges each "
                  "intruder projected this far ahead on straight lines (0: none, the default)")
      ->check(CLI::Range(0U, static_cast<unsigned>(lookahead::kMaxHorizonS)));
  cmd->add_option("--property", a->properties,
                  "VNN-LIB property over normalised inputs and raw outputs (VNN-COMP's units), "
                  "decided on the blob's integer network: violated blocks the export, and the "
                  "manifest records each with its SHA-256, result and time")
      ->check(CLI::ExistingFile);
  cmd->add_option("--physical-property", a->physical_properties,
                  "The same, for a property over physical inputs and the engine's outputs")
      ->check(CLI::ExistingFile);
  cmd->add_option("--state-property", a->state_properties,
                  "The same, for a property over encounter states through the observation builder "
                  "(acas verify --state's form: X_0..X_10, the engine's outputs)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--property-timeout", a->property_timeout,
                  "Seconds per property before it is recorded unknown (0: no limit)")
      ->check(CLI::NonNegativeNumber);
#ifdef ACAS_HAVE_TUNE
  auto* study = cmd->add_option("--study", a->study,
                                "Study file: export a trial's network, certified by the study "
                                "config's gates on its evaluation set (schemas/tune.md)")
                    ->excludes(model)
                    ->excludes(csv)
                    ->excludes(calibration_encounters)
                    ->excludes(calibration_random)
                    ->check(CLI::ExistingFile);
  auto* trial =
      cmd->add_option("--trial", a->trial, "With --study: the trial id (`acas tune status`)")
          ->needs(study);
  cmd->add_option("--seed-index", a->seed_index,
                  "With --study: this seed's network (default: the one the study counts)")
      ->needs(study)
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--gate", a->gates,
                  "NAME=VALUE, overrides a gate (max_p_nmac, max_risk_ratio, max_p_alert, "
                  "max_p_reversal, min_action_agreement, require_stable); without --study only "
                  "min_action_agreement applies");
  cmd->callback([a, model, study, trial] {
    if (study->count() == 0 && model->count() == 0) {
      throw CLI::RequiredError("--model or --study");
    }
    if (study->count() > 0 && trial->count() == 0) {
      throw CLI::RequiredError("--trial (with --study)");
    }
    study->count() > 0 ? run_study_export(*a) : run_export(*a);
  });
#else
  model->required();
  cmd->callback([a] { run_export(*a); });
#endif
}

}  // namespace acas::cli
