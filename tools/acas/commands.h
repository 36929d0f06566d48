// Each file *_command.cc adds one group of subcommands to the `acas` program.
#pragma once

#include <CLI/CLI.hpp>

namespace acas::cli {

void add_keygen_command(CLI::App& app);
void add_import_nnet_command(CLI::App& app);
void add_export_nnet_command(CLI::App& app);
void add_onnx_commands(CLI::App& app);
void add_export_command(CLI::App& app);
void add_blob_commands(CLI::App& app);
void add_encounters_commands(CLI::App& app);
void add_train_command(CLI::App& app);
void add_eval_command(CLI::App& app);
void add_verify_command(CLI::App& app);
#ifdef ACAS_HAVE_PLOT
void add_plot_commands(CLI::App& app);
#endif
#ifdef ACAS_HAVE_TUNE
void add_tune_commands(CLI::App& app);
#endif
#ifdef ACAS_HAVE_STREAM
void add_stream_command(CLI::App& app);
void add_replay_command(CLI::App& app);
void add_decode_command(CLI::App& app);
#endif

}  // namespace acas::cli
