// The float model file: a FloatMlp on disk, little-endian binary. schemas/float_model.md is the
// normative description of the format; this is its only reader and writer.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "offline/model/float_mlp.h"

namespace acas::offline {

inline constexpr char kFloatModelMagic[8] = {'A', 'C', 'A', 'S', 'F', 'M', 'L', 'P'};
inline constexpr std::uint16_t kFloatModelFormatVersion = 1;

// The file's bytes (header, tensors, CRC-32C trailer). Throws std::invalid_argument if the
// model does not validate.
// Whether a file's bytes start like a float model (rather than, say, a weight blob).
bool has_float_model_magic(std::span<const std::uint8_t> bytes);

std::vector<std::byte> serialize_float_model(const FloatMlp& model);

// Parses and validates bytes; `source` names them in error messages (usually the path).
// Throws std::runtime_error saying what is wrong, at which byte offset, and what to do.
FloatMlp deserialize_float_model(std::span<const std::byte> bytes, const std::string& source);

// Writes atomically (temporary file in the same directory, fsync, rename).
void save_float_model(const FloatMlp& model, const std::filesystem::path& path);

// Throws std::runtime_error (see deserialize_float_model), also when the file cannot be read.
FloatMlp load_float_model(const std::filesystem::path& path);

// CRC-32C (Castagnoli, reflected, init and final xor 0xFFFFFFFF), as used by the trailer.
std::uint32_t crc32c(std::span<const std::byte> bytes);

}  // namespace acas::offline
