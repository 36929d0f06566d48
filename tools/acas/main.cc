// `acas`: the offline toolchain's command line. Every failure ends here as one line on stderr
// and a non-zero exit; nothing is written that a failure would leave half done.
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "tools/acas/cli_support.h"
#include "tools/acas/commands.h"

int main(int argc, char** argv) {
  acas::cli::set_command_line(argc, argv);
  CLI::App app{
      "acas: simulate encounters, train, evaluate, quantize, sign and inspect ACAS policies"};
  app.require_subcommand(1);
  acas::cli::add_keygen_command(app);
  acas::cli::add_import_nnet_command(app);
  acas::cli::add_export_nnet_command(app);
  acas::cli::add_onnx_commands(app);
  acas::cli::add_export_command(app);
  acas::cli::add_blob_commands(app);
  acas::cli::add_encounters_commands(app);
  acas::cli::add_train_command(app);
  acas::cli::add_eval_command(app);
  acas::cli::add_verify_command(app);
#ifdef ACAS_HAVE_PLOT
  acas::cli::add_plot_commands(app);
#endif
#ifdef ACAS_HAVE_TUNE
  acas::cli::add_tune_commands(app);
#endif
#ifdef ACAS_HAVE_STREAM
  acas::cli::add_stream_command(app);
  acas::cli::add_replay_command(app);
  acas::cli::add_decode_command(app);
#endif
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::cerr << "acas: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
