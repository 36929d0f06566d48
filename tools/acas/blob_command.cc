#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "offline/common/atomic_file.h"
#include "offline/common/csv_rows.h"
#include "offline/model/float_model_file.h"
#include "tools/acas/cli_support.h"
#include "tools/acas/commands.h"

namespace acas::cli {
namespace {

nlohmann::json manifest_json(std::span<const std::uint8_t> manifest) {
  return nlohmann::json::parse(manifest.begin(), manifest.end(), nullptr,
                               /*allow_exceptions=*/false);
}

std::string dims_text(const blob::Header& h) {
  std::ostringstream out;
  for (std::size_t i = 0; i <= h.num_layers; ++i) {
    out << (i == 0 ? "" : " -> ") << h.dims[i];
  }
  return out.str();
}

void inspect(const std::string& path) {
  const auto bytes = offline::read_file(path);
  blob::BlobInfo info;
  const blob::BlobStatus status = blob::peek(bytes, &info);
  if (status != blob::BlobStatus::kOk) {
    throw std::runtime_error(path + ": cannot read header: " + blob::to_string(status));
  }
  const blob::Header& h = info.header;
  std::cout << "file:                " << path << " (" << bytes.size() << " bytes)\n"
            << "format version:      " << h.format_version << "\n"
            << "observation version: " << h.observation_version << "\n"
            << "network:             " << dims_text(h) << " (" << int{h.num_layers}
            << " weight layers, hidden ReLU)\n"
            << "advisory rule:       " << (h.output_rule == 0 ? "argmax" : "argmin") << "\n"
            << "look-ahead:          "
            << (h.lookahead_s == 0 ? std::string("none") : std::to_string(h.lookahead_s) + " s")
            << "\n"
            << "input scale:         " << h.input_scale << "\n"
            << "golden vectors:      " << h.golden_count << "\n"
            << "key id:              " << hex(h.key_id) << "\n"
            << "sha256 digest:       " << hex(info.digest) << "\n"
            << "manifest:            " << h.manifest_bytes << " bytes\n";
  const nlohmann::json manifest = manifest_json(info.manifest);
  std::cout << (manifest.is_discarded() ? std::string(info.manifest.begin(), info.manifest.end())
                                        : manifest.dump(2))
            << "\n(header read without verification; `acas blob verify` checks the signature)\n";
}

void verify(const std::string& path, const std::string& pubkey, const std::string& kernel_flag) {
  const mlp::KernelOps& kernel = choose_kernel(kernel_flag);
  offline::ArmedBlob armed = arm_blob(path, pubkey, kernel);
  std::cout << blob::to_string(armed.loader->state()) << ": " << path
            << " verified (CRC-32C, SHA-256 " << hex(armed.loader->digest())
            << ", Ed25519 signature), " << armed.loader->header().golden_count
            << " golden vectors exact on kernel " << mlp::to_string(kernel.id) << "\n";
}

std::vector<std::string> output_names(const blob::Loader& loader,
                                      std::span<const std::uint8_t> blob_bytes) {
  blob::BlobInfo info;
  std::vector<std::string> names;
  if (blob::peek(blob_bytes, &info) == blob::BlobStatus::kOk) {
    const nlohmann::json manifest = manifest_json(info.manifest);
    if (manifest.is_object() && manifest.contains("model") &&
        manifest["model"].contains("output_names")) {
      names = manifest["model"]["output_names"].get<std::vector<std::string>>();
    }
  }
  names.resize(loader.header().dims[loader.header().num_layers]);
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i].empty()) {
      names[i] = "output " + std::to_string(i);
    }
  }
  return names;
}

void run(const std::string& path, const std::string& pubkey, const std::string& input_path,
         const std::string& kernel_flag, const std::string& float_model_path) {
  const mlp::KernelOps& kernel = choose_kernel(kernel_flag);
  offline::ArmedBlob armed = arm_blob(path, pubkey, kernel);
  mlp::Engine& engine = armed.loader->engine();
  const offline::CsvRows rows = offline::read_csv_rows(input_path, engine.input_dim());
  const std::vector<std::string> names = output_names(*armed.loader, armed.bytes);
  const std::size_t out = engine.output_dim();
  std::optional<offline::FloatMlp> float_model;
  if (!float_model_path.empty()) {
    float_model = offline::load_float_model(float_model_path);
    if (float_model->input_dim() != engine.input_dim() ||
        float_model->output_dim() != engine.output_dim()) {
      throw std::runtime_error(float_model_path + ": float model shape differs from the blob's");
    }
  }
  std::cout << "kernel: " << mlp::to_string(kernel.id)
            << "  rule: " << (engine.rule() == mlp::OutputRule::kArgMax ? "argmax" : "argmin")
            << "\n";
  std::vector<float> q(config::kMaxBatch * out);
  for (std::size_t start = 0; start < rows.rows(); start += config::kMaxBatch) {
    const std::size_t batch = std::min(config::kMaxBatch, rows.rows() - start);
    const std::span<const float> inputs(&rows.values[start * rows.columns], batch * rows.columns);
    if (engine.infer(inputs, batch, q) != mlp::EngineStatus::kOk) {
      throw std::logic_error("inference failed on an armed engine");
    }
    for (std::size_t b = 0; b < batch; ++b) {
      const std::span<const float> row(&q[b * out], out);
      const std::uint16_t advisory = mlp::select_output(row, engine.rule());
      std::cout << "row " << start + b + 1 << ": q =";
      for (const float v : row) {
        std::cout << " " << std::setprecision(7) << v;
      }
      std::cout << "  advisory " << advisory << " " << names[advisory];
      if (float_model) {
        const Eigen::Map<const Eigen::VectorXf> x(&inputs[b * rows.columns],
                                                  static_cast<Eigen::Index>(rows.columns));
        const std::uint16_t float_advisory = float_model->select(float_model->forward_one(x));
        std::cout << "  (float: " << names[float_advisory]
                  << (float_advisory == advisory ? ", same)" : ", DIFFERENT)");
      }
      std::cout << "\n";
    }
  }
}

}  // namespace

void add_blob_commands(CLI::App& app) {
  auto* group = app.add_subcommand("blob", "Inspect, verify and run signed weight blobs");
  group->require_subcommand(1);

  auto* inspect_cmd =
      group->add_subcommand("inspect", "Print a blob's header, digest, key id and manifest");
  auto inspect_path = std::make_shared<std::string>();
  inspect_cmd->add_option("blob", *inspect_path, "Weight blob")->required();
  inspect_cmd->callback([inspect_path] { inspect(*inspect_path); });

  struct Args {
    std::string blob, pubkey, kernel, input, float_model;
  };
  auto args = std::make_shared<Args>();
  auto* verify_cmd = group->add_subcommand(
      "verify", "Verify a blob as the flight code does and arm it (exit 0 only when ARMED)");
  auto* run_cmd = group->add_subcommand(
      "run", "Arm a blob and evaluate it on the rows of a CSV file (one column per input)");
  for (CLI::App* cmd : {verify_cmd, run_cmd}) {
    cmd->add_option("blob", args->blob, "Weight blob")->required();
    cmd->add_option("--pubkey", args->pubkey, "Trusted Ed25519 public key file (from acas keygen)")
        ->required();
    cmd->add_option("--kernel", args->kernel,
                    "Force a kernel: reference, avx2, avx512vnni, neon, neon-dot (default: "
                    "ACAS_KERNEL, else the fastest this CPU runs)");
  }
  run_cmd->add_option("--input", args->input, "CSV file of input rows")->required();
  run_cmd->add_option("--float-model", args->float_model,
                      "Also show the advisory of this float model (the blob's source)");
  verify_cmd->callback([args] { verify(args->blob, args->pubkey, args->kernel); });
  run_cmd->callback(
      [args] { run(args->blob, args->pubkey, args->input, args->kernel, args->float_model); });
}

}  // namespace acas::cli
