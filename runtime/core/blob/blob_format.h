// The weight blob, format v2 (v1 still read): constants, the header codec and the section layout.
// schemas/blob.md is the normative description; this file and that one change together. The writer
// (offline/ export) and the loader (blob_loader.h) both use this code, so they cannot disagree on a
// byte.
#pragma once

#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <span>

#include "runtime/core/blob/blob_status.h"
#include "runtime/core/blob/signature.h"
#include "runtime/core/config/capacities.h"

namespace acas::blob {

static_assert(std::endian::native == std::endian::little,
              "the blob is little-endian and is read in place");

inline constexpr std::array<std::uint8_t, 8> kMagic = {'A', 'C', 'A', 'S', 'B', 'L', 'O', 'B'};
// v2 added the precision byte (v1's first reserved byte, zero there: a v1 blob is kInt8); v3 the
// look-ahead horizon (v2's first reserved byte, zero there: no look-ahead).
inline constexpr std::uint16_t kFormatVersion = 3;
inline constexpr std::uint16_t kOldestFormatVersion = 1;
inline bool format_version_supported(std::uint16_t version) {
  return version >= kOldestFormatVersion && version <= kFormatVersion;
}
inline constexpr std::size_t kHeaderBytes = 128;
inline constexpr std::size_t kSectionAlignment = 64;

// Trailer: CRC-32C of everything before it, 4 zero bytes, SHA-256 of everything before the
// digest, Ed25519 signature of the digest.
inline constexpr std::size_t kTrailerCrcOffset = 0;
inline constexpr std::size_t kTrailerDigestOffset = 8;
inline constexpr std::size_t kTrailerSignatureOffset = kTrailerDigestOffset + kDigestBytes;
inline constexpr std::size_t kTrailerBytes = kTrailerSignatureOffset + kSignatureBytes;
inline constexpr std::size_t kMinBlobBytes = kHeaderBytes + kTrailerBytes;

struct Header {
  std::uint16_t format_version = kFormatVersion;
  std::uint16_t observation_version = 0;
  std::uint32_t total_bytes = 0;
  std::uint8_t num_layers = 0;
  std::uint8_t output_rule = 0;  // mlp::OutputRule
  std::uint16_t golden_count = 0;
  std::uint32_t manifest_bytes = 0;
  std::array<std::uint16_t, config::kMaxLayers + 1>
      dims{};  // input width, then each layer's outputs
  float input_scale = 0.0F;
  KeyId key_id{};
  std::uint8_t precision = 0;    // mlp::Precision; v2 on (0 in v1)
  std::uint8_t lookahead_s = 0;  // look-ahead horizon, 0: none (core/lookahead); v3 on (0 before)
};

void encode_header(const Header& header, std::span<std::uint8_t, kHeaderBytes> out);
// Reads the fields without judging them; check_header does that.
Header decode_header(std::span<const std::uint8_t, kHeaderBytes> bytes);
// Capacity and consistency of the header fields, and zero reserved bytes.
BlobStatus check_header(const Header& header, std::span<const std::uint8_t, kHeaderBytes> bytes);

struct Section {
  std::size_t offset = 0;
  std::size_t bytes = 0;
};

// Tensors in file order: the input normalisation, then per layer the weights, the bias and two
// parameter arrays (multiplier and shift for hidden layers, out_scale and out_offset for the
// output layer), then the golden inputs and outputs, then the manifest.
enum InputSection : std::size_t { kInputLo, kInputHi, kInputMean, kInputRange, kInputSections };
enum LayerSection : std::size_t { kWeights, kBias, kParamA, kParamB, kLayerSections };

struct Layout {
  std::array<Section, kInputSections> input{};
  std::array<std::array<Section, kLayerSections>, config::kMaxLayers> layers{};
  Section golden_inputs;
  Section golden_outputs;
  Section manifest;
  std::size_t trailer_offset = 0;
  std::size_t total_bytes = 0;
};

// Bytes of one weight: 1 (kInt8) or 2 (kInt16).
std::size_t weight_element_bytes(const Header& header);

// The layout is a pure function of the header: offsets are never read from the file. Only valid
// for a header that passed check_header (so no size can overflow).
Layout compute_layout(const Header& header);

// Calls visit(section) for every section in file order.
template <typename Visit>
void for_each_section(const Layout& layout, std::size_t num_layers, Visit&& visit) {
  for (const Section& s : layout.input) {
    visit(s);
  }
  for (std::size_t l = 0; l < num_layers; ++l) {
    for (const Section& s : layout.layers[l]) {
      visit(s);
    }
  }
  visit(layout.golden_inputs);
  visit(layout.golden_outputs);
  visit(layout.manifest);
}

}  // namespace acas::blob
