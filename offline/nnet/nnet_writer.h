// Writer of the NNet text format (tests/data/nnet/README.md), so that the field's verifiers read
// our float models. read_nnet() reads back exactly the network written (every float is printed
// with the digits that parse back to the same float).
#pragma once

#include <filesystem>
#include <string>

#include "offline/model/float_mlp.h"

namespace acas::offline {

// The file's text. NNet holds one output mean and range for all outputs and no advisory rule
// (readers take argmin): throws std::invalid_argument if the model's output affine differs
// between outputs, or a layer is wider than read_nnet() accepts.
std::string write_nnet(const FloatMlp& model);

// Writes atomically (offline/common/atomic_file.h).
void save_nnet(const FloatMlp& model, const std::filesystem::path& path);

}  // namespace acas::offline
