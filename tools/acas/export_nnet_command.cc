#include <iostream>
#include <stdexcept>

#include "offline/model/float_model_file.h"
#include "offline/nnet/nnet_writer.h"
#include "tools/acas/commands.h"

namespace acas::cli {

void add_export_nnet_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "export-nnet", "Write a float model in the NNet text format (the ACAS Xu verifiers' input)");
  struct Args {
    std::string input, output;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("model", args->input, "Float model file")->required()->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", args->output, "NNet file to write")->required();
  cmd->callback([args] {
    const offline::FloatMlp model = offline::load_float_model(args->input);
    try {
      offline::save_nnet(model, args->output);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(args->input + ": " + e.what());
    }
    std::cout << "exported " << args->input << " -> " << args->output
              << (model.rule() == mlp::OutputRule::kArgMax
                      ? " (advisory = argmax: NNet readers, acas import-nnet too, assume argmin)"
                      : "")
              << "\n";
  });
}

}  // namespace acas::cli
