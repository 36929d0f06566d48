#include "runtime/core/blob/blob_format.h"

#include <cstring>

#include "runtime/core/lookahead/lookahead.h"
#include "runtime/core/mlp/model_view.h"

namespace acas::blob {
namespace {

// Header field offsets (schemas/blob.md, "Header").
constexpr std::size_t kOffMagic = 0;
constexpr std::size_t kOffFormatVersion = 8;
constexpr std::size_t kOffObservationVersion = 10;
constexpr std::size_t kOffTotalBytes = 12;
constexpr std::size_t kOffNumLayers = 16;
constexpr std::size_t kOffOutputRule = 17;
constexpr std::size_t kOffGoldenCount = 18;
constexpr std::size_t kOffManifestBytes = 20;
constexpr std::size_t kOffDims = 24;
constexpr std::size_t kOffInputScale = kOffDims + 2 * (config::kMaxLayers + 1);  // 42
constexpr std::size_t kOffKeyId = kOffInputScale + 4;                            // 46
constexpr std::size_t kOffPrecision = kOffKeyId + kKeyIdBytes;                   // 54
constexpr std::size_t kOffLookahead = kOffPrecision + 1;                         // 55
constexpr std::size_t kOffReserved = kOffLookahead + 1;                          // 56
static_assert(kOffReserved <= kHeaderBytes);

template <typename T>
void put(std::span<std::uint8_t, kHeaderBytes> out, std::size_t offset, T value) {
  std::memcpy(out.data() + offset, &value, sizeof(T));
}

template <typename T>
T get(std::span<const std::uint8_t, kHeaderBytes> in, std::size_t offset) {
  T value{};
  std::memcpy(&value, in.data() + offset, sizeof(T));
  return value;
}

std::size_t align(std::size_t offset) {
  return config::round_up(offset, kSectionAlignment);
}

}  // namespace

void encode_header(const Header& header, std::span<std::uint8_t, kHeaderBytes> out) {
  std::memset(out.data(), 0, kHeaderBytes);
  std::memcpy(out.data() + kOffMagic, kMagic.data(), kMagic.size());
  put(out, kOffFormatVersion, header.format_version);
  put(out, kOffObservationVersion, header.observation_version);
  put(out, kOffTotalBytes, header.total_bytes);
  put(out, kOffNumLayers, header.num_layers);
  put(out, kOffOutputRule, header.output_rule);
  put(out, kOffGoldenCount, header.golden_count);
  put(out, kOffManifestBytes, header.manifest_bytes);
  for (std::size_t i = 0; i < header.dims.size(); ++i) {
    put(out, kOffDims + 2 * i, header.dims[i]);
  }
  put(out, kOffInputScale, header.input_scale);
  std::memcpy(out.data() + kOffKeyId, header.key_id.data(), kKeyIdBytes);
  put(out, kOffPrecision, header.precision);
  put(out, kOffLookahead, header.lookahead_s);
}

Header decode_header(std::span<const std::uint8_t, kHeaderBytes> bytes) {
  Header h;
  h.format_version = get<std::uint16_t>(bytes, kOffFormatVersion);
  h.observation_version = get<std::uint16_t>(bytes, kOffObservationVersion);
  h.total_bytes = get<std::uint32_t>(bytes, kOffTotalBytes);
  h.num_layers = get<std::uint8_t>(bytes, kOffNumLayers);
  h.output_rule = get<std::uint8_t>(bytes, kOffOutputRule);
  h.golden_count = get<std::uint16_t>(bytes, kOffGoldenCount);
  h.manifest_bytes = get<std::uint32_t>(bytes, kOffManifestBytes);
  for (std::size_t i = 0; i < h.dims.size(); ++i) {
    h.dims[i] = get<std::uint16_t>(bytes, kOffDims + 2 * i);
  }
  h.input_scale = get<float>(bytes, kOffInputScale);
  std::memcpy(h.key_id.data(), bytes.data() + kOffKeyId, kKeyIdBytes);
  h.precision = get<std::uint8_t>(bytes, kOffPrecision);
  h.lookahead_s = get<std::uint8_t>(bytes, kOffLookahead);
  return h;
}

BlobStatus check_header(const Header& header, std::span<const std::uint8_t, kHeaderBytes> bytes) {
  for (std::size_t i = kOffReserved; i < kHeaderBytes; ++i) {
    if (bytes[i] != 0) {
      return BlobStatus::kBadHeader;
    }
  }
  if (header.output_rule > static_cast<std::uint8_t>(mlp::OutputRule::kArgMin)) {
    return BlobStatus::kBadHeader;
  }
  // v1 reserved the precision byte; v2 knows two precisions.
  const std::uint8_t highest = header.format_version >= 2
                                   ? static_cast<std::uint8_t>(mlp::Precision::kInt16)
                                   : static_cast<std::uint8_t>(mlp::Precision::kInt8);
  if (header.precision > highest) {
    return BlobStatus::kBadHeader;
  }
  // Before v3 the look-ahead byte was reserved, so zero.
  const std::uint8_t longest = header.format_version >= 3 ? lookahead::kMaxHorizonS : 0;
  if (header.lookahead_s > longest) {
    return BlobStatus::kBadHeader;
  }
  if (header.num_layers == 0 || header.num_layers > config::kMaxLayers) {
    return BlobStatus::kDimsOverCapacity;
  }
  for (std::size_t i = 0; i < header.dims.size(); ++i) {
    const bool used = i <= header.num_layers;
    if (used && (header.dims[i] == 0 || header.dims[i] > config::kMaxWidth)) {
      return BlobStatus::kDimsOverCapacity;
    }
    if (!used && header.dims[i] != 0) {
      return BlobStatus::kBadHeader;
    }
  }
  if (header.golden_count == 0 || header.golden_count > config::kMaxGoldenVectors) {
    return BlobStatus::kBadGoldenCount;
  }
  if (header.manifest_bytes > config::kMaxManifestBytes) {
    return BlobStatus::kManifestTooLarge;
  }
  return BlobStatus::kOk;
}

std::size_t weight_element_bytes(const Header& header) {
  return header.precision == static_cast<std::uint8_t>(mlp::Precision::kInt16)
             ? sizeof(std::int16_t)
             : sizeof(std::int8_t);
}

Layout compute_layout(const Header& header) {
  Layout layout;
  std::size_t cursor = kHeaderBytes;
  auto place = [&cursor](std::size_t bytes) {
    const Section s{align(cursor), bytes};
    cursor = s.offset + bytes;
    return s;
  };
  const std::size_t in = header.dims[0];
  for (Section& s : layout.input) {
    s = place(in * sizeof(float));
  }
  for (std::size_t l = 0; l < header.num_layers; ++l) {
    const std::size_t inputs = header.dims[l];
    const std::size_t outputs = header.dims[l + 1];
    layout.layers[l][kWeights] = place(inputs * outputs * weight_element_bytes(header));
    layout.layers[l][kBias] = place(outputs * 4);
    layout.layers[l][kParamA] = place(outputs * 4);
    layout.layers[l][kParamB] = place(outputs * 4);
  }
  const std::size_t out = header.dims[header.num_layers];
  layout.golden_inputs = place(std::size_t{header.golden_count} * in * sizeof(float));
  layout.golden_outputs = place(std::size_t{header.golden_count} * out * sizeof(std::int32_t));
  layout.manifest = place(header.manifest_bytes);
  layout.trailer_offset = align(cursor);
  layout.total_bytes = layout.trailer_offset + kTrailerBytes;
  return layout;
}

const char* to_string(BlobStatus status) {
  switch (status) {
    case BlobStatus::kOk:
      return "ok";
    case BlobStatus::kTruncated:
      return "truncated";
    case BlobStatus::kBadMagic:
      return "bad magic (not a weight blob)";
    case BlobStatus::kUnsupportedVersion:
      return "unsupported format version";
    case BlobStatus::kSizeMismatch:
      return "size mismatch (bytes after the blob's end)";
    case BlobStatus::kCrcMismatch:
      return "CRC mismatch";
    case BlobStatus::kDigestMismatch:
      return "digest mismatch";
    case BlobStatus::kUntrustedKey:
      return "untrusted key";
    case BlobStatus::kBadSignature:
      return "bad signature";
    case BlobStatus::kBadHeader:
      return "bad header field";
    case BlobStatus::kDimsOverCapacity:
      return "dims over capacity";
    case BlobStatus::kBadGoldenCount:
      return "bad golden vector count";
    case BlobStatus::kManifestTooLarge:
      return "manifest too large";
    case BlobStatus::kLayoutMismatch:
      return "layout mismatch";
    case BlobStatus::kNonZeroPadding:
      return "non-zero padding";
    case BlobStatus::kObservationMismatch:
      return "observation contract version mismatch";
    case BlobStatus::kMisalignedBuffer:
      return "blob buffer not 8-byte aligned";
    case BlobStatus::kModelInvalid:
      return "model tensor out of range";
    case BlobStatus::kArenaTooSmall:
      return "arena too small";
    case BlobStatus::kGoldenMismatch:
      return "golden mismatch";
    case BlobStatus::kCryptoUnavailable:
      return "crypto library unavailable";
  }
  return "unknown blob status";
}

}  // namespace acas::blob
