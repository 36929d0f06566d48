#include "tools/acas/cli_support.h"

#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <stdexcept>

#include "offline/common/atomic_file.h"
#include "offline/common/digest.h"
#include "offline/common/provenance_path.h"
#include "offline/export/signing_key.h"
#include "offline/model/float_model_file.h"
#include "runtime/core/lookahead/lookahead.h"
#include "runtime/core/mlp/dispatch.h"
#include "tools/acas/build_info.h"

namespace acas::cli {

const mlp::KernelOps& choose_kernel(const std::string& flag) {
  const mlp::KernelRequest request = mlp::kernel_request(flag.c_str());
  const mlp::KernelOps* ops = nullptr;
  const mlp::DispatchStatus status =
      mlp::select_kernel(request.name, mlp::detect_cpu_features(), &ops);
  if (status != mlp::DispatchStatus::kOk) {
    throw std::runtime_error(std::string("kernel '") + request.name + "' (" + request.source +
                             "): " + mlp::to_string(status));
  }
  return *ops;
}

std::unique_ptr<LoadedPolicy> load_policy(const PolicySource& source,
                                          const std::vector<offline::Encounter>& calibration,
                                          const offline::FlyOptions& options,
                                          std::size_t calibration_encounters) {
  const mlp::KernelOps& kernel = choose_kernel(source.kernel);
  const std::vector<std::uint8_t> bytes = offline::read_file(source.model);
  auto loaded = std::make_unique<LoadedPolicy>();
  if (source.lookahead_s < -1 || source.lookahead_s > lookahead::kMaxHorizonS) {
    throw std::invalid_argument("--lookahead " + std::to_string(source.lookahead_s) +
                                " is outside 0.." + std::to_string(lookahead::kMaxHorizonS) + " s");
  }
  const auto horizon = static_cast<std::uint8_t>(std::max(source.lookahead_s, 0));
  if (offline::has_float_model_magic(bytes)) {
    loaded->float_model = offline::load_float_model(source.model);
    const offline::FloatMlp& model = loaded->float_model;
    offline::check_observation_contract(static_cast<std::size_t>(model.input_dim()),
                                        static_cast<std::size_t>(model.output_dim()),
                                        model.observation_version(), source.model);
    loaded->policy = offline::float_policy(model, horizon);
    if (source.float_model_as_float) {
      loaded->description = {{"path", "float"}, {"model", source.model}};
    } else {
      // The export recipe with its default settings, calibrated and checked as `acas export
      // --calibration-encounters` does on the same encounters: the network flown is the one
      // export would seal.
      const offline::Calibration c = offline::in_flight_calibration(
          model, calibration, calibration_encounters, options.dynamics, source.calibration_name);
      offline::ExportSettings settings;
      settings.kernel = &kernel;
      offline::PreparedExport prepared = offline::prepare_export(model, c, settings);
      loaded->quantized = std::move(prepared.quantized);
      loaded->policy = offline::int8_policy(loaded->quantized, kernel, horizon);
      loaded->description = {{"path", offline::to_string(loaded->quantized.precision)},
                             {"quantized_from", source.model},
                             {"quantization", prepared.quantization}};
    }
  } else {
    if (source.pubkey.empty()) {
      throw std::invalid_argument(source.model + " is a blob: give its public key with --pubkey");
    }
    try {
      loaded->policy = offline::blob_policy(bytes, offline::read_public_key(source.pubkey), kernel);
    } catch (const std::runtime_error& e) {
      throw std::runtime_error(source.model + ": " + e.what());
    }
    const std::uint8_t own = loaded->policy()->lookahead_s();
    if (source.lookahead_s >= 0 && source.lookahead_s != own) {
      throw std::invalid_argument(source.model + " flies with a look-ahead of " +
                                  std::to_string(own) + " s (its header), not " +
                                  std::to_string(source.lookahead_s) +
                                  " s: export the model with --lookahead to fly another");
    }
    loaded->description = {{"path", "int8"}, {"blob", source.model}};
  }
  loaded->description["lookahead_s"] = loaded->policy()->lookahead_s();
  if (loaded->description["path"] != "float") {
    loaded->description["kernel"] = mlp::to_string(kernel.id);
  }
  loaded->description["policy"] = loaded->policy()->describe();
  return loaded;
}

void print_imported(const std::string& input, const offline::FloatMlp& model,
                    const std::string& output) {
  std::cout << "imported " << input << ": " << model.input_dim() << " inputs, "
            << model.num_layers() << " weight layers, " << model.output_dim()
            << " outputs (advisory = "
            << (model.rule() == mlp::OutputRule::kArgMax ? "argmax" : "argmin") << ") -> " << output
            << "\n";
}

offline::ArmedBlob arm_blob(const std::string& blob_path, const std::string& pubkey_path,
                            const mlp::KernelOps& kernel) {
  try {
    return offline::arm_blob(offline::read_file(blob_path), offline::read_public_key(pubkey_path),
                             blob::kAnyObservation, kernel);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(blob_path + ": " + e.what());
  }
}

namespace {
std::atomic<bool> g_stop_requested{false};
extern "C" void request_stop(int) {
  g_stop_requested = true;
}
}  // namespace

const std::atomic<bool>* stop_on_signals() {
  std::signal(SIGINT, request_stop);
  std::signal(SIGTERM, request_stop);
  return &g_stop_requested;
}

namespace {
std::string& stored_command_line() {
  static std::string line;
  return line;
}
}  // namespace

void set_command_line(int argc, char** argv) {
  std::string line = "acas";
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool plain = !arg.empty() && arg.find_first_of(" \t'\"\\$") == std::string::npos;
    line += " " + (plain ? arg : "'" + arg + "'");
  }
  stored_command_line() = line;
}

const std::string& command_line() {
  return stored_command_line();
}

nlohmann::json provenance(const nlohmann::json& source) {
  return {{"created_utc", utc_now()},
          {"toolchain", {{"name", "acas"}, {"version", kVersion}, {"git_commit", kGitCommit}}},
          {"command", command_line()},
          {"source", source}};
}

void write_provenance_file(const std::filesystem::path& dir, const nlohmann::json& source) {
  const std::filesystem::path path = dir / "provenance.json";
  if (!std::filesystem::exists(path)) {
    std::filesystem::create_directories(dir);
    offline::write_file_atomically(path, provenance(source).dump(2) + "\n");
  }
}

nlohmann::json file_reference(const std::string& path) {
  return {{"path", offline::provenance_path(path)},
          {"sha256", offline::sha256_hex(offline::read_file(path))}};
}

void print_export_report(const std::string& path, const offline::ExportResult& result,
                         const offline::Calibration& calibration, const offline::SigningKey& key) {
  const offline::QuantizationReport& r = result.report;
  std::cout << std::setprecision(6) << "quantized on " << calibration.inputs.cols()
            << " calibration inputs (" << calibration.inputs_source.value("kind", std::string("?"))
            << ")\n"
            << offline::to_string(result.precision) << " vs float on " << r.samples
            << " held-out inputs (kernel " << r.kernel << "): same action "
            << 100.0 * r.agreement_rate << "%, max |Q_quantized - Q_float| " << r.max_abs_error
            << ", mean " << r.mean_abs_error << "; wherever the float margin exceeds "
            << r.disagreement_margin << " the actions agree\n"
            << "wrote " << path << " (" << result.blob.size() << " bytes, " << result.golden
            << " golden vectors, key id " << hex(blob::key_id(key.public_key)) << ")\n";
}

}  // namespace acas::cli
