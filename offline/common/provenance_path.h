// How an artifact names the files it was made from: relative to the working directory of the
// command that made it (as a user gives paths), never as this machine's absolute path, so that a
// manifest, a study file or an encounter set made here can be re-checked on another machine by
// the SHA-256 beside the name.
#pragma once

#include <filesystem>
#include <string>

namespace acas::offline {

// `path` relative to the current directory (std::filesystem::proximate): "runs/t1/model.fmlp",
// or "../data/x.enc" for a file beside it; a path on another root stays as given.
std::string provenance_path(const std::filesystem::path& path);

}  // namespace acas::offline
