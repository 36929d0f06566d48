#include <Eigen/Core>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "offline/common/atomic_file.h"
#include "offline/model/float_model_file.h"
#include "offline/nnet/nnet_reader.h"
#include "offline/verify/float_verifier.h"
#include "offline/verify/vnnlib.h"
#include "tools/acas/cli_support.h"
#include "tools/acas/commands.h"

namespace acas::cli {
namespace {

struct VerifyArgs {
  std::string model, property, json_out;
  bool physical = false;
  double timeout = 0.0;
  unsigned threads = 0;
};

offline::FloatMlp load_network(const std::string& path) {
  const std::filesystem::path p(path);
  return p.extension() == ".nnet" ? offline::read_nnet(p) : offline::load_float_model(p);
}

std::string vector_text(const char* name, const Eigen::VectorXd& v) {
  std::ostringstream out;
  out << std::setprecision(9);
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    out << (i == 0 ? "" : ", ") << name << "_" << i << " = " << v(i);
  }
  return out.str();
}

nlohmann::json to_array(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

void run_verify(const VerifyArgs& a) {
  const offline::FloatMlp model = load_network(a.model);
  const offline::verify::Property stated = offline::verify::read_vnnlib(a.property);
  const offline::verify::Property property =
      a.physical ? offline::verify::to_network_units(stated, model) : stated;
  std::size_t constraints = 0;
  for (const auto& term : property.unsafe) {
    constraints += term.size();
  }
  std::cout << "model " << a.model << ": " << model.input_dim() << " inputs, " << model.num_layers()
            << " weight layers, " << model.output_dim() << " outputs\n"
            << "property " << a.property << " ("
            << (a.physical ? "physical units, mapped through the model's normalisation"
                           : "normalised inputs, raw outputs")
            << "): " << property.regions.size() << " input box(es), " << property.unsafe.size()
            << " unsafe conjunction(s) of " << constraints << " constraint(s)\n";
  const offline::verify::VerifyResult r =
      offline::verify::verify_float(model, property, {a.timeout, a.threads});
  std::cout << "bounded " << r.boxes << " boxes in " << std::fixed << std::setprecision(3)
            << r.seconds << " s\n"
            << std::defaultfloat;
  nlohmann::json report = {{"result", offline::verify::to_string(r.verdict)},
                           {"model", file_reference(a.model)},
                           {"property", file_reference(a.property)},
                           {"units", a.physical ? "physical" : "network"},
                           {"boxes", r.boxes},
                           {"seconds", r.seconds}};
  if (r.verdict == offline::verify::Verdict::kViolated) {
    const Eigen::VectorXd x = r.counterexample.cast<double>();
    const Eigen::VectorXd y = r.outputs.cast<double>();
    const Eigen::VectorXd physical_x =
        x.cwiseProduct(model.input().range.cast<double>()) + model.input().mean.cast<double>();
    const Eigen::VectorXd reported_y =
        y.cwiseProduct(model.output().scale.cast<double>()) + model.output().offset.cast<double>();
    std::cout << "counterexample, normalised: " << vector_text("X", x) << "\n"
              << "counterexample, physical:   " << vector_text("x", physical_x) << "\n"
              << "raw outputs there:          " << vector_text("Y", y) << "\n"
              << "reported outputs there:     " << vector_text("y", reported_y) << "\n";
    report["counterexample"] = {{"normalized_input", to_array(x)},
                                {"physical_input", to_array(physical_x)},
                                {"raw_output", to_array(y)},
                                {"reported_output", to_array(reported_y)}};
  }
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
      std::cout << "violated (the counterexample above, re-checked by the plain evaluator)\n";
      break;
    case offline::verify::Verdict::kUnknown:
      std::cout << "unknown (" << r.reason << ")\n";
      break;
  }
}

}  // namespace

void add_verify_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "verify",
      "Prove a VNN-LIB property of a float network, or find a counterexample (sound and "
      "complete; the last line is holds, violated or unknown)");
  auto a = std::make_shared<VerifyArgs>();
  cmd->add_option("--model", a->model, "Float model file or NNet network")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--property", a->property, "VNN-LIB property (its asserts: the unsafe set)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_flag("--physical", a->physical,
                "The property speaks of physical inputs and reported outputs, not of the "
                "normalised inputs and raw outputs (VNN-COMP's convention)");
  cmd->add_option("--timeout", a->timeout,
                  "Give up with unknown after this many seconds (0: never)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--threads", a->threads, "Worker threads (0: one per core)");
  cmd->add_option("--json", a->json_out, "Write the result, the counterexample and the time here");
  cmd->callback([a] { run_verify(*a); });
}

}  // namespace acas::cli
