// The one export recipe, from a float model to a signed weight blob, in two steps:
// - prepare: post-training quantization on calibration inputs (settings search and the choice of
//   int8 or int16, QuantizeOptions) and the quantized-vs-float report through the runtime engine
//   on held-out inputs;
// - seal: golden vectors, the provenance manifest, the signature.
// `acas export` (also --study), `acas train --export-key`, `acas eval` of a float model and the
// tuning tasks all quantize through prepare_export, so the metrics any of them reports for a float
// model are those of the blob export would write from it.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "offline/export/signing_key.h"
#include "offline/model/float_mlp.h"
#include "offline/quantize/compare.h"
#include "offline/quantize/quantize.h"
#include "offline/sim/dynamics.h"
#include "offline/sim/encounter.h"
#include "runtime/core/mlp/kernel.h"

namespace acas::offline {

// Inputs (features x samples, physical units) to calibrate on and, never overlapping them, to
// check the int8 model on; each with a JSON description for the manifest.
struct Calibration {
  Eigen::MatrixXf inputs;
  nlohmann::json inputs_source;
  Eigen::MatrixXf check;
  nlohmann::json check_source;
};

// For a trained policy: the observations the float policy meets flying encounters, calibrated
// on the first half of `encounters` (at most `per_half` of them flown) and checked on the
// second half. Throws std::invalid_argument with fewer than 2 encounters.
Calibration in_flight_calibration(const FloatMlp& model, const std::vector<Encounter>& encounters,
                                  std::size_t per_half, const DynamicsConfig& dynamics,
                                  const std::string& source);

struct ExportSettings {
  std::string activation = "search";  // search | max | percentile (QuantizeOptions)
  double percentile = 99.99;
  std::string precision = "auto";          // auto | int8 | int16 (QuantizeOptions::precision)
  std::size_t golden = 8;                  // golden vectors, the first rows of the check set
  const mlp::KernelOps* kernel = nullptr;  // for the report; null: this CPU's best
  // The look-ahead horizon the blob flies with, s (0: none; at most lookahead::kMaxHorizonS).
  std::uint8_t lookahead_s = 0;
  // Merged into the manifest (toolchain, source model, training run...).
  nlohmann::json provenance = nlohmann::json::object();
};

struct ExportResult {
  std::vector<std::uint8_t> blob;
  mlp::Precision precision = mlp::Precision::kInt8;
  QuantizationReport report;
  std::size_t golden = 0;
  nlohmann::json manifest;
};

// What prepare_export returns: the quantized network, its report, and the manifest's
// "quantization" section (settings, precision, calibration, check, agreement, margin).
struct PreparedExport {
  QuantizedModel quantized;
  QuantizationReport report;
  QuantizeDiagnostics diagnostics;
  nlohmann::json quantization;
};

// Throws std::invalid_argument for a bad setting, std::runtime_error if quantization or the
// engine refuses the model.
PreparedExport prepare_export(const FloatMlp& model, const Calibration& calibration,
                              const ExportSettings& settings);

// The blob of a prepared network: golden vectors (the first rows of the check set), manifest
// (settings.provenance merged in), signature. Deterministic but for what provenance holds. Throws
// std::invalid_argument for a look-ahead beyond what the flight code flies (check_lookahead).
ExportResult seal_export(const FloatMlp& model, const PreparedExport& prepared,
                         const Calibration& calibration, const SigningKey& key,
                         const ExportSettings& settings);

// prepare_export, then seal_export.
ExportResult export_blob(const FloatMlp& model, const Calibration& calibration,
                         const SigningKey& key, const ExportSettings& settings);

// Names of the outputs for the two contracts the project knows: the 9 combined advisories of the
// DQN (DESIGN.md, "Actions") and the 5 advisories of the public ACAS Xu networks; else empty.
std::vector<std::string> output_names(const FloatMlp& model);

}  // namespace acas::offline
