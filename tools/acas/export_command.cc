#include <chrono>
#include <ctime>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "offline/common/atomic_file.h"
#include "offline/common/csv_rows.h"
#include "offline/eval/evaluate.h"
#include "offline/export/blob_writer.h"
#include "offline/model/float_model_file.h"
#include "offline/quantize/compare.h"
#include "offline/quantize/quantize.h"
#include "offline/sim/encounter_file.h"
#include "tools/acas/build_info.h"
#include "tools/acas/cli_support.h"
#include "tools/acas/commands.h"

namespace acas::cli {
namespace {

struct ExportArgs {
  std::string model, key, output, calibration_csv, calibration_encounters, activation = "search",
                                                                           kernel;
  std::size_t calibration_random = 10000;
  std::size_t check_random = 10000;
  std::size_t golden = 8;
  std::uint64_t seed = 1;
  double percentile = 99.99;
};

// Names of the advisories for the two output contracts the project knows: the 9 combined actions
// of the DQN (DESIGN.md, "Actions") and the 5 advisories of the public ACAS Xu networks.
std::vector<std::string> output_names(const offline::FloatMlp& model) {
  if (model.output_dim() == 9 && model.rule() == mlp::OutputRule::kArgMax) {
    std::vector<std::string> names;
    for (const char* v : {"CLIMB", "CLEAR", "DESCEND"}) {
      for (const char* h : {"LEFT", "CLEAR", "RIGHT"}) {
        names.push_back(std::string(v) + "/" + h);
      }
    }
    names[4] = "COC";
    return names;
  }
  if (model.output_dim() == 5 && model.rule() == mlp::OutputRule::kArgMin) {
    return {"COC", "weak left", "weak right", "strong left", "strong right"};
  }
  return {};
}

Eigen::MatrixXf csv_matrix(const std::string& path, Eigen::Index inputs) {
  const offline::CsvRows rows = offline::read_csv_rows(path, static_cast<std::size_t>(inputs));
  return Eigen::Map<const Eigen::MatrixXf>(rows.values.data(), inputs,
                                           static_cast<Eigen::Index>(rows.rows()));
}

void run_export(const ExportArgs& a) {
  const std::vector<std::uint8_t> model_bytes = offline::read_file(a.model);
  const offline::FloatMlp model = offline::load_float_model(a.model);
  const offline::SigningKey key = offline::read_signing_key(a.key);
  const mlp::KernelOps& kernel = choose_kernel(a.kernel);

  // Calibration and check inputs: uniform over the input ranges, a CSV, or (for a trained
  // policy) the observations the float policy meets flying an encounter set: calibrated on the
  // first half of the set, checked on the second.
  Eigen::MatrixXf calibration;
  Eigen::MatrixXf check;
  nlohmann::json calibration_json;
  nlohmann::json check_json;
  if (!a.calibration_encounters.empty()) {
    const offline::EncounterSet set = offline::load_encounter_set(a.calibration_encounters);
    const std::size_t half = set.encounters.size() / 2;
    if (half == 0) {
      throw std::invalid_argument(a.calibration_encounters +
                                  ": needs at least 2 encounters to calibrate and check");
    }
    const std::vector<offline::Encounter> first(set.encounters.begin(),
                                                set.encounters.begin() + half);
    const std::vector<offline::Encounter> second(set.encounters.begin() + half,
                                                 set.encounters.end());
    const offline::PolicyFactory policy = offline::float_policy(model);
    const std::size_t per_part = std::max<std::size_t>(1, a.calibration_random / 40);
    calibration = offline::collect_observations(first, policy, {}, per_part);
    check = offline::collect_observations(second, policy, {}, per_part);
    calibration_json = {{"kind", "observations in flight"},
                        {"encounters", a.calibration_encounters},
                        {"flown", std::min(per_part, half)},
                        {"count", calibration.cols()}};
    check_json = {{"kind", "observations in flight, other encounters"},
                  {"encounters", a.calibration_encounters},
                  {"count", check.cols()}};
  } else if (!a.calibration_csv.empty()) {
    calibration = csv_matrix(a.calibration_csv, model.input_dim());
    calibration_json = {
        {"kind", "csv"}, {"path", a.calibration_csv}, {"count", calibration.cols()}};
  } else {
    calibration = offline::random_inputs(model.input(), a.calibration_random, a.seed);
    calibration_json = {
        {"kind", "uniform in-range"}, {"count", a.calibration_random}, {"seed", a.seed}};
  }
  if (check.cols() == 0) {
    // Judged on inputs the calibration never saw.
    check = offline::random_inputs(model.input(), a.check_random, a.seed + 1);
    check_json = {{"kind", "uniform in-range"}, {"count", check.cols()}, {"seed", a.seed + 1}};
  }
  offline::QuantizeOptions options;
  if (a.activation == "search") {
    // The default: the best of the quantizer's grid on a validation set of its own seed.
    options.search = true;
  } else if (a.activation == "percentile") {
    options.activation = offline::ActivationCalibration::kPercentile;
    options.percentile = a.percentile;
  } else if (a.activation != "max") {
    throw std::invalid_argument("--activation must be search, max or percentile, not '" +
                                a.activation + "'");
  }
  offline::QuantizeDiagnostics diagnostics;
  const offline::QuantizedModel quantized =
      offline::quantize(model, calibration, options, &diagnostics);

  const offline::QuantizationReport report =
      offline::compare(model, quantized, check, mlp::to_string(kernel.id));

  const std::size_t golden =
      std::min<std::size_t>(a.golden, static_cast<std::size_t>(check.cols()));
  offline::BlobContents contents;
  contents.model = &quantized;
  contents.golden_inputs.assign(check.data(), check.data() + golden * check.rows());

  const nlohmann::json manifest = {
      {"format", "acas-blob-manifest/1"},
      {"created_utc", utc_now()},
      {"toolchain", {{"name", "acas"}, {"version", kVersion}, {"git_commit", kGitCommit}}},
      {"source", {{"float_model", a.model}, {"sha256", hex(blob::sha256(model_bytes))}}},
      {"model",
       {{"dims",
         [&] {
           std::vector<int> dims{static_cast<int>(model.input_dim())};
           for (const auto& layer : model.layers()) {
             dims.push_back(static_cast<int>(layer.weights.rows()));
           }
           return dims;
         }()},
        {"output_rule", model.rule() == mlp::OutputRule::kArgMax ? "argmax" : "argmin"},
        {"output_names", output_names(model)},
        {"observation_version", model.observation_version()}}},
      {"quantization",
       {{"calibration", calibration_json},
        {"activation", a.activation},
        {"check", check_json},
        {"kernel", report.kernel},
        {"max_abs_q_error", report.max_abs_error},
        {"mean_abs_q_error", report.mean_abs_error},
        {"action_agreement", report.agreement_rate}}},
      {"golden", {{"count", golden}, {"from", "first rows of the check set"}}}};
  contents.manifest_json = manifest.dump();
  const std::vector<std::uint8_t> bytes = offline::write_blob(contents, key);
  offline::write_file_atomically(a.output, std::as_bytes(std::span(bytes)));

  std::cout << std::setprecision(6) << "quantized " << a.model << " on " << calibration.cols()
            << " calibration inputs\n"
            << "int8 vs float on " << report.samples << " held-out inputs (kernel " << report.kernel
            << "): same action " << 100.0 * report.agreement_rate << "%, max |Q_int8 - Q_float| "
            << report.max_abs_error << ", mean " << report.mean_abs_error << "\n"
            << "wrote " << a.output << " (" << bytes.size() << " bytes, " << golden
            << " golden vectors, key id " << hex(blob::key_id(key.public_key)) << ")\n";
}

}  // namespace

void add_export_command(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("export", "Quantize a float model to int8 and write a signed weight blob");
  auto a = std::make_shared<ExportArgs>();
  cmd->add_option("--model", a->model, "Float model file")->required()->check(CLI::ExistingFile);
  cmd->add_option("--key", a->key, "Secret signing key (PREFIX.key from acas keygen)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", a->output, "Blob file to write")->required();
  auto* csv = cmd->add_option("--calibration", a->calibration_csv,
                              "CSV of calibration inputs, one column per input")
                  ->check(CLI::ExistingFile);
  cmd->add_option("--calibration-encounters", a->calibration_encounters,
                  "Encounter set: calibrate on the observations the float policy meets flying "
                  "its first half, check on its second half")
      ->excludes(csv)
      ->check(CLI::ExistingFile);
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
  cmd->add_option("--kernel", a->kernel, "Kernel for the report (default: fastest)");
  cmd->callback([a] { run_export(*a); });
}

}  // namespace acas::cli
