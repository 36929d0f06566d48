#include <iostream>
#include <map>

#include "offline/model/float_model_file.h"
#include "offline/onnx/onnx_model.h"
#include "tools/acas/cli_support.h"
#include "tools/acas/commands.h"

namespace acas::cli {
namespace {

void add_import_onnx(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "import-onnx",
      "Read an MLP in ONNX (e.g. from torch.onnx.export or VNN-COMP) into a float model file");
  struct Args {
    std::string input, output;
    mlp::OutputRule rule = mlp::OutputRule::kArgMax;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("onnx", args->input, "ONNX file")->required()->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", args->output, "Float model file to write")->required();
  // ONNX has no advisory rule, and the wrong one inverts the policy: the user says which.
  const std::map<std::string, mlp::OutputRule> rules{{"argmax", mlp::OutputRule::kArgMax},
                                                     {"argmin", mlp::OutputRule::kArgMin}};
  cmd->add_option("--advisory", args->rule,
                  "Which output is the advisory: argmax (Q-values, our policies) or argmin "
                  "(costs, the ACAS Xu networks)")
      ->required()
      ->transform(CLI::CheckedTransformer(rules, CLI::ignore_case));
  cmd->callback([args] {
    const offline::FloatMlp model = offline::import_onnx(args->input, args->rule);
    offline::save_float_model(model, args->output);
    print_imported(args->input, model, args->output);
  });
}

void add_export_onnx(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "export-onnx",
      "Write a float model as ONNX (Gemm and Relu, normalized inputs to raw outputs, as in "
      "VNN-COMP's ACAS Xu networks) for verifiers and PyTorch");
  struct Args {
    std::string input, output;
    bool physical = false;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("model", args->input, "Float model file")->required()->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", args->output, "ONNX file to write")->required();
  cmd->add_flag("--physical-inputs", args->physical,
                "Put the input normalization (Sub mean, Div range; no clamp) in the graph, so "
                "that it reads physical inputs");
  cmd->callback([args] {
    const offline::FloatMlp model = offline::load_float_model(args->input);
    offline::save_onnx(model, args->physical, args->output);
    std::cout << "exported " << args->input << " -> " << args->output << ": "
              << (args->physical ? "physical" : "normalized") << " inputs, " << model.num_layers()
              << " Gemm layers, raw outputs (before the model's output scale and offset)\n";
  });
}

}  // namespace

void add_onnx_commands(CLI::App& app) {
  add_import_onnx(app);
  add_export_onnx(app);
}

}  // namespace acas::cli
