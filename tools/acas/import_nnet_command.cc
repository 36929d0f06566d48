#include "offline/model/float_model_file.h"
#include "offline/nnet/nnet_reader.h"
#include "tools/acas/cli_support.h"
#include "tools/acas/commands.h"

namespace acas::cli {

void add_import_nnet_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "import-nnet",
      "Read a network in the NNet text format (e.g. the public ACAS Xu networks) "
      "into a float model file");
  struct Args {
    std::string input, output;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("nnet", args->input, "NNet file")->required()->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", args->output, "Float model file to write")->required();
  cmd->callback([args] {
    const offline::FloatMlp model = offline::read_nnet(args->input);
    offline::save_float_model(model, args->output);
    print_imported(args->input, model, args->output);
  });
}

}  // namespace acas::cli
