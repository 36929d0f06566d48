#include <Eigen/Core>
#include <functional>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include "offline/common/atomic_file.h"
#include "offline/export/signing_key.h"
#include "offline/model/float_model_file.h"
#include "offline/nnet/nnet_reader.h"
#include "offline/verify/float_verifier.h"
#include "offline/verify/integer_verifier.h"
#include "offline/verify/state_verifier.h"
#include "offline/verify/symmetry.h"
#include "offline/verify/vnnlib.h"
#include "runtime/core/advisory/actions.h"
#include "tools/acas/blob_proof.h"
#include "tools/acas/cli_support.h"
#include "tools/acas/commands.h"

namespace acas::cli {
namespace {

struct VerifyArgs {
  std::string model, pubkey, property, json_out;
  bool physical = false;
  bool state = false;
  bool mirror = false;
  double timeout = 0.0;
  unsigned threads = 0;
  std::size_t samples = 10000;
};

offline::FloatMlp load_network(const std::string& path) {
  const std::filesystem::path p(path);
  return p.extension() == ".nnet" ? offline::read_nnet(p) : offline::load_float_model(p);
}

nlohmann::json to_array(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

// One vector of a counterexample: printed on its own line, and under `key` in the JSON report.
struct WitnessRow {
  const char* label;
  const char* symbol;
  const char* key;
  Eigen::VectorXd values;
};

void report_witness(const std::vector<WitnessRow>& rows, nlohmann::json& report) {
  nlohmann::json witness;
  for (const WitnessRow& row : rows) {
    std::cout << row.label << vector_text(row.symbol, row.values) << "\n";
    witness[row.key] = to_array(row.values);
  }
  report["counterexample"] = witness;
}

std::size_t constraint_count(const offline::verify::Property& p) {
  std::size_t n = 0;
  for (const auto& term : p.unsafe) {
    n += term.size();
  }
  return n;
}

void print_property(const VerifyArgs& a, const offline::verify::Property& p, const char* units) {
  std::cout << "property " << a.property << " (" << units << "): " << p.regions.size()
            << " input box(es), " << p.unsafe.size() << " unsafe conjunction(s) of "
            << constraint_count(p) << " constraint(s)\n";
}

// The common end of both forms: the time, the JSON report, the result word last.
void finish(const VerifyArgs& a, const offline::verify::VerifyResult& r, nlohmann::json report,
            const char* checked_by) {
  std::cout << "bounded " << r.boxes << " boxes in " << std::fixed << std::setprecision(3)
            << r.seconds << " s\n"
            << std::defaultfloat;
  report["result"] = offline::verify::to_string(r.verdict);
  report["model"] = file_reference(a.model);
  report["property"] = file_reference(a.property);
  report["units"] = a.state || a.mirror ? "state" : a.physical ? "physical" : "network";
  report["boxes"] = r.boxes;
  report["seconds"] = r.seconds;
  if (!r.reason.empty()) {
    report["reason"] = r.reason;
  }
  if (!a.json_out.empty()) {
    offline::write_file_atomically(a.json_out, report.dump(2) + "\n");
    std::cout << "wrote " << a.json_out << "\n";
  }
  switch (r.verdict) {
    case offline::verify::Verdict::kHolds:
      std::cout << "holds\n";
      break;
    case offline::verify::Verdict::kViolated:
      std::cout << "violated (the counterexample above, re-checked by " << checked_by << ")\n";
      break;
    case offline::verify::Verdict::kUnknown:
      std::cout << "unknown (" << r.reason << ")\n";
      break;
  }
}

void verify_float_model(const VerifyArgs& a) {
  const offline::FloatMlp model = load_network(a.model);
  const offline::verify::Property stated = offline::verify::read_vnnlib(a.property);
  const offline::verify::Property property =
      a.physical ? offline::verify::to_network_units(stated, model) : stated;
  std::cout << "model " << a.model << ": " << model.input_dim() << " inputs, " << model.num_layers()
            << " weight layers, " << model.output_dim() << " outputs\n";
  print_property(a, property,
                 a.physical ? "physical units, mapped through the model's normalisation"
                            : "normalised inputs, raw outputs");
  const offline::verify::VerifyResult r =
      offline::verify::verify_float(model, property, {a.timeout, a.threads});
  nlohmann::json report = {{"network", "float"}};
  if (r.verdict == offline::verify::Verdict::kViolated) {
    const Eigen::VectorXd x = r.counterexample.cast<double>();
    const Eigen::VectorXd y = r.outputs.cast<double>();
    const Eigen::VectorXd physical_x =
        x.cwiseProduct(model.input().range.cast<double>()) + model.input().mean.cast<double>();
    const Eigen::VectorXd reported_y =
        y.cwiseProduct(model.output().scale.cast<double>()) + model.output().offset.cast<double>();
    report_witness({{"counterexample, normalised: ", "X", "normalized_input", x},
                    {"counterexample, physical:   ", "x", "physical_input", physical_x},
                    {"raw outputs there:          ", "Y", "raw_output", y},
                    {"reported outputs there:     ", "y", "reported_output", reported_y}},
                   report);
  }
  finish(a, r, report, "the plain evaluator");
}

void verify_blob(const VerifyArgs& a) {
  const mlp::KernelOps& kernel = choose_kernel("");
  BlobUnderProof blob = open_for_proof(offline::read_file(a.model),
                                       offline::read_public_key(a.pubkey), kernel, a.model);
  const mlp::ModelView& view = blob.view;
  const offline::verify::Property property = offline::verify::read_vnnlib(a.property);
  std::cout << "blob " << a.model << ": " << view.layers[0].inputs << " inputs, " << view.num_layers
            << " weight layers, " << view.layers[view.num_layers - 1].outputs << " outputs, "
            << offline::to_string(view.precision) << ", armed on kernel "
            << mlp::to_string(kernel.id) << "\n";
  print_property(a, property,
                 a.physical
                     ? "physical inputs, the engine's outputs"
                     : "normalised inputs, raw outputs, through the manifest's network_units");
  const offline::verify::IntegerVerifyResult r =
      prove(blob, property, a.physical, a.timeout, a.threads);
  nlohmann::json report = {{"network", "blob"}, {"precision", offline::to_string(view.precision)}};
  if (r.result.verdict == offline::verify::Verdict::kViolated) {
    const Eigen::VectorXd x = r.result.counterexample.cast<double>();
    const Eigen::VectorXd y = r.result.outputs.cast<double>();
    const Eigen::VectorXd physical_x = r.physical_input.cast<double>();
    const Eigen::VectorXd quantized = r.quantized_input.cast<double>();
    report_witness({{"counterexample, as stated: ", "X", "input", x},
                    {"counterexample, physical:  ", "x", "physical_input", physical_x},
                    {"quantized by the engine:   ", "z", "quantized_input", quantized},
                    {"outputs there, as stated:  ", "Y", "output", y}},
                   report);
  }
  finish(a, r.result, report, "the runtime engine on the verified blob");
}

Eigen::VectorXd to_double(const Eigen::VectorXf& v) {
  return v.cast<double>();
}

void print_state_property(const VerifyArgs& a, const offline::verify::StateProperty& property) {
  std::cout << "property " << a.property << " (encounter states through the observation builder"
            << (a.mirror ? "; the mirror symmetry" : "; reported outputs")
            << "): " << property.regions.size() << " state box(es), previous advisory "
            << advisory::action_name(property.advisory.previous_action()) << ", alert "
            << property.advisory.alert_seconds() << " s\n";
}

// The witness rows of a state property: the state, its observation, the outputs there; for the
// mirror (`select`: the network's advisory of its outputs) the outputs at the mirror too, and the
// two advisories.
std::vector<WitnessRow> state_witness(
    const VerifyArgs& a, const offline::verify::StateVerifyResult& r,
    const std::function<std::uint8_t(const Eigen::VectorXf&)>& select) {
  std::vector<WitnessRow> rows{
      {"counterexample state:       ", "s", "state", to_double(r.result.counterexample)},
      {"its observation:            ", "x", "observation", to_double(r.observation)},
      {"reported outputs there:     ", "y", "reported_output", to_double(r.result.outputs)}};
  if (a.mirror) {
    const Eigen::VectorXd y = to_double(r.result.outputs);
    const Eigen::Index k = y.size() / 2;
    rows.back() = {"outputs there:              ", "y", "reported_output", y.head(k)};
    rows.push_back({"outputs at the mirror:      ", "y'", "mirrored_output", y.tail(k)});
    const std::uint8_t action = select(r.result.outputs.head(k));
    const std::uint8_t mirrored = select(r.result.outputs.tail(k));
    std::cout << "advisory " << advisory::action_name(action) << " there, "
              << advisory::action_name(mirrored) << " at the mirror (not "
              << advisory::action_name(offline::verify::mirror_action(action)) << ")\n";
  }
  return rows;
}

// A property over encounter states (--state), or the mirror symmetry over a region of them
// (--mirror), on a blob's integer network as the runtime engine computes it: the witness is a
// state that the observation builder and the engine confirm.
void verify_blob_states(const VerifyArgs& a) {
  const mlp::KernelOps& kernel = choose_kernel("");
  BlobUnderProof blob = open_for_proof(offline::read_file(a.model),
                                       offline::read_public_key(a.pubkey), kernel, a.model);
  const mlp::ModelView& view = blob.view;
  const offline::verify::StateProperty property =
      offline::verify::to_state_property(offline::verify::read_vnnlib(a.property, a.mirror));
  std::cout << "blob " << a.model << ": " << view.layers[0].inputs << " inputs, " << view.num_layers
            << " weight layers, " << view.layers[view.num_layers - 1].outputs << " outputs, "
            << offline::to_string(view.precision) << ", armed on kernel "
            << mlp::to_string(kernel.id) << "\n";
  print_state_property(a, property);
  const offline::verify::StateVerifyResult r =
      a.mirror ? prove_symmetry(blob, property, a.timeout, a.samples, a.threads)
               : prove_state(blob, property, a.timeout, a.samples, a.threads);
  nlohmann::json report = {{"network", "blob"},
                           {"precision", offline::to_string(view.precision)},
                           {"over", a.mirror ? "mirror" : "state"}};
  if (r.result.verdict == offline::verify::Verdict::kViolated) {
    report_witness(state_witness(a, r,
                                 [&view](const Eigen::VectorXf& q) {
                                   return static_cast<std::uint8_t>(mlp::select_output(
                                       std::span<const float>(q.data(), q.size()), view.rule));
                                 }),
                   report);
  }
  finish(a, r.result, report,
         "the observation builder and the runtime engine on the verified blob");
}

// The same for a float network, evaluated by the plain evaluator.
void verify_encounter_states(const VerifyArgs& a) {
  if (!a.pubkey.empty()) {
    verify_blob_states(a);
    return;
  }
  const offline::FloatMlp model = load_network(a.model);
  const offline::verify::StateProperty property =
      offline::verify::to_state_property(offline::verify::read_vnnlib(a.property, a.mirror));
  std::cout << "model " << a.model << ": " << model.input_dim() << " inputs, " << model.num_layers()
            << " weight layers, " << model.output_dim() << " outputs\n";
  print_state_property(a, property);
  const offline::verify::VerifyOptions options{a.timeout, a.threads};
  const offline::verify::StateVerifyResult r =
      a.mirror ? offline::verify::verify_symmetry(model, property.regions, property.advisory,
                                                  options, a.samples)
               : offline::verify::verify_state(model, property, options, a.samples);
  nlohmann::json report = {{"network", "float"}, {"over", a.mirror ? "mirror" : "state"}};
  if (r.result.verdict == offline::verify::Verdict::kViolated) {
    report_witness(state_witness(a, r,
                                 [&model](const Eigen::VectorXf& q) {
                                   return static_cast<std::uint8_t>(model.select(q));
                                 }),
                   report);
  }
  finish(a, r.result, report, "the observation builder and the plain evaluator");
}

void run_verify(const VerifyArgs& a) {
  if (a.state || a.mirror) {
    verify_encounter_states(a);
    return;
  }
  if (!a.pubkey.empty()) {
    verify_blob(a);
    return;
  }
  if (std::filesystem::path(a.model).extension() != ".nnet" &&
      !offline::has_float_model_magic(offline::read_file(a.model))) {
    throw std::invalid_argument(a.model +
                                " is neither a float model nor an NNet network; a blob needs "
                                "its public key: --pubkey PREFIX.pub");
  }
  verify_float_model(a);
}

}  // namespace

void add_verify_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "verify",
      "Prove a VNN-LIB property of a float network or of a blob's integer network, or find a "
      "counterexample (sound and complete; the last line is holds, violated or unknown)");
  auto a = std::make_shared<VerifyArgs>();
  cmd->add_option("--model", a->model, "Float model file, NNet network, or signed blob")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--pubkey", a->pubkey,
                  "Public key of a blob (PREFIX.pub): verify the integer network the runtime "
                  "engine computes (with --state and --mirror too)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--property", a->property, "VNN-LIB property (its asserts: the unsafe set)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_flag("--physical", a->physical,
                "The property speaks of physical inputs and reported outputs (a blob's: the "
                "engine's), not of the normalised inputs and raw outputs (VNN-COMP's convention)");
  cmd->add_flag("--state", a->state,
                "The property's inputs are the encounter state the observation builder takes "
                "(X_0..X_8 ownship velocity, intruder relative position, intruder velocity; X_9 "
                "the previous advisory, X_10 the alert seconds, fixed), its outputs the reported "
                "ones (offline/verify/README.md)");
  cmd->add_flag("--mirror", a->mirror,
                "Decide the mirror symmetry over the file's region of encounter states (a region "
                "alone: X_0..X_10 as for --state, no Y_j): the mirrored encounter gives the "
                "advisory with LEFT and RIGHT swapped");
  cmd->add_option("--samples", a->samples,
                  "With --state or --mirror: random states tried for a counterexample before the "
                  "branch and bound (a search, no part of a proof)")
      ->capture_default_str();
  cmd->add_option("--timeout", a->timeout,
                  "Give up with unknown after this many seconds (0: never)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--threads", a->threads, "Worker threads (0: one per core)");
  cmd->add_option("--json", a->json_out, "Write the result, the counterexample and the time here");
  cmd->callback([a] { run_verify(*a); });
}

}  // namespace acas::cli
