// Reader of the NNet text format (Kyle Julian, Stanford 2016; the public ACAS Xu networks).
// The format is described in tests/data/nnet/README.md.
#pragma once

#include <filesystem>
#include <istream>
#include <string>

#include "offline/model/float_mlp.h"

namespace acas::offline {

// Sanity caps: a file declaring more is rejected before anything is allocated.
inline constexpr long long kMaxNnetLayers = 64;
inline constexpr long long kMaxNnetWidth = 4096;

// The network as a FloatMlp with OutputRule::kArgMin (ACAS Xu outputs are costs) and
// observation_version 0. The single output mean/range become a per-output affine
// (scale = range, offset = mean). Throws std::runtime_error "<file>:<line>: <what was expected>"
// on a missing or unreadable file, wrong value counts, non-numbers, negative, absurd or
// inconsistent sizes, truncation and trailing content.
FloatMlp read_nnet(const std::filesystem::path& path);

// The same from a stream; `source` names it in error messages.
FloatMlp read_nnet(std::istream& in, const std::string& source);

}  // namespace acas::offline
