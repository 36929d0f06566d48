// Files the toolchain writes appear whole or not at all (DESIGN.md, offline rules): the bytes go
// to a temporary file in the destination's directory, are fsync'ed, and the temporary is renamed
// over the destination, then the directory is fsync'ed. A reader sees the old file or the new
// one, never a torn one; a crash leaves at most a stray "<name>.tmp.XXXXXX".
#pragma once

#include <sys/types.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string_view>
#include <vector>

namespace acas::offline {

// Throws std::runtime_error naming the path and the failing step (with strerror) on failure;
// the temporary file is removed then. `mode` is the new file's permission bits.
void write_file_atomically(const std::filesystem::path& path, std::span<const std::byte> bytes,
                           mode_t mode = 0644);
void write_file_atomically(const std::filesystem::path& path, std::string_view text,
                           mode_t mode = 0644);

// Whole file, or an exception naming the path and the reason.
std::vector<std::uint8_t> read_file(const std::filesystem::path& path);

}  // namespace acas::offline
