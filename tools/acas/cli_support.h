// Pieces every `acas` subcommand shares: kernel choice, loading a blob into an armed engine.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "offline/common/digest.h"
#include "offline/common/utc_time.h"
#include "offline/eval/armed_blob.h"
#include "offline/eval/evaluate.h"
#include "offline/export/exporter.h"
#include "offline/model/float_mlp.h"
#include "offline/quantize/quantize.h"
#include "runtime/core/blob/blob_loader.h"
#include "runtime/core/mlp/kernel.h"

namespace acas::cli {

// --kernel NAME, else the ACAS_KERNEL environment variable, else the fastest this CPU runs.
const mlp::KernelOps& choose_kernel(const std::string& flag);

// offline::arm_blob of a blob file under the public key in `pubkey_path`, for any observation
// version; its refusals name the file.
offline::ArmedBlob arm_blob(const std::string& blob_path, const std::string& pubkey_path,
                            const mlp::KernelOps& kernel);

// A model file as a policy, the same way for every command that flies one. A float model
// (`acas train`'s model.fmlp) flies as float, or is quantized through the export recipe
// (offline/export: prepare_export, default settings) on in_flight_calibration of the calibration
// encounters (`calibration_encounters` flown per half), exactly as `acas export
// --calibration-encounters` does. A blob is verified under the public key. The policy points
// into this object.
struct PolicySource {
  std::string model, pubkey, kernel;
  std::string calibration_name;       // the calibration encounters, as the manifest would name them
  bool float_model_as_float = false;  // a blob is int8 whatever this says
  // Look-ahead horizon, s (runtime/core/lookahead). A float model flies with this one (-1: none);
  // a blob flies with its header's, and another asked for here is refused.
  int lookahead_s = -1;
};
struct LoadedPolicy {
  offline::FloatMlp float_model;
  offline::QuantizedModel quantized;
  offline::PolicyFactory policy;
  nlohmann::json description;  // "path" (int8 or float) and where it came from
};
std::unique_ptr<LoadedPolicy> load_policy(const PolicySource& source,
                                          const std::vector<offline::Encounter>& calibration,
                                          const offline::FlyOptions& options,
                                          std::size_t calibration_encounters);

using offline::hex;

// The line an import command ends with: what was read, its shape and advisory rule, where it went.
void print_imported(const std::string& input, const offline::FloatMlp& model,
                    const std::string& output);

// Installs handlers for SIGINT and SIGTERM and returns the flag they set, for the long commands
// (training, a tune task) that checkpoint and stop when asked.
const std::atomic<bool>* stop_on_signals();

// The command line this process was started with ("acas export --model m.fmlp ..."), recorded
// in every artifact it writes; main() sets it first.
void set_command_line(int argc, char** argv);
const std::string& command_line();

// The manifest fields every blob the CLI writes carries: creation time, toolchain version and
// commit, the command line, and `source` (what it was made from).
nlohmann::json provenance(const nlohmann::json& source);

// A file an artifact was made from: its path as provenance_path gives it and its SHA-256.
nlohmann::json file_reference(const std::string& path);

// DIR/provenance.json: provenance(source) for an artifact that is a directory (a training run,
// a study's runs), written once, by the command that made it; a later one (a resume) keeps it.
void write_provenance_file(const std::filesystem::path& dir, const nlohmann::json& source);

// What export wrote: calibration, the int8-vs-float agreement on the check inputs, the file.
void print_export_report(const std::string& path, const offline::ExportResult& result,
                         const offline::Calibration& calibration, const offline::SigningKey& key);

using offline::utc_now;

}  // namespace acas::cli
