// Files the toolchain writes appear whole or not at all: a temporary file beside the target,
// fsync, rename, fsync of the directory. A killed run never leaves a half-written result.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string_view>
#include <vector>

namespace acas::offline {

void write_file_atomically(const std::filesystem::path& path, std::span<const std::uint8_t> bytes);
void write_file_atomically(const std::filesystem::path& path, std::string_view text);

// Whole file, or an exception naming the path and the reason.
std::vector<std::uint8_t> read_file(const std::filesystem::path& path);

}  // namespace acas::offline
