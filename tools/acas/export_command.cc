#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include "offline/common/atomic_file.h"
#include "offline/common/csv_rows.h"
#include "offline/export/exporter.h"
#include "offline/model/float_model_file.h"
#include "offline/quantize/compare.h"
#include "offline/sim/encounter_file.h"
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

  // Calibration and check inputs: the observations a trained policy meets in flight, a CSV, or
  // uniform over the input ranges; the check inputs are never the calibration inputs.
  offline::Calibration calibration;
  if (!a.calibration_encounters.empty()) {
    const offline::EncounterSet set = offline::load_encounter_set(a.calibration_encounters);
    calibration = offline::in_flight_calibration(
        model, set.encounters, std::max<std::size_t>(1, a.calibration_random / 40), {},
        a.calibration_encounters);
  } else if (!a.calibration_csv.empty()) {
    calibration.inputs = csv_matrix(a.calibration_csv, model.input_dim());
    calibration.inputs_source = {
        {"kind", "csv"}, {"path", a.calibration_csv}, {"count", calibration.inputs.cols()}};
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
  offline::ExportSettings settings;
  settings.activation = a.activation;
  settings.percentile = a.percentile;
  settings.golden = a.golden;
  settings.kernel = &kernel;
  settings.provenance =
      provenance({{"float_model", a.model}, {"sha256", hex(blob::sha256(model_bytes))}});
  const offline::ExportResult result = offline::export_blob(model, calibration, key, settings);
  offline::write_file_atomically(a.output, std::as_bytes(std::span(result.blob)));
  print_export_report(a.output, result, calibration, key);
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
