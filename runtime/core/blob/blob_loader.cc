#include "runtime/core/blob/blob_loader.h"

#include <cstring>

#include "runtime/core/blob/crc32c.h"

namespace acas::blob {
namespace {

std::span<const std::uint8_t, kHeaderBytes> header_bytes(std::span<const std::uint8_t> blob) {
  return blob.first<kHeaderBytes>();
}

template <typename T>
const T* tensor(std::span<const std::uint8_t> blob, const Section& s) {
  // Sections start at 64-byte offsets and the buffer is 8-byte aligned, so this is aligned.
  return reinterpret_cast<const T*>(blob.data() + s.offset);
}

// Size, magic and version: what tells "not a blob" and "a blob of another version" apart from
// corruption, before the trailer position can even be trusted.
BlobStatus check_envelope(std::span<const std::uint8_t> blob) {
  if (blob.size() < kMinBlobBytes) {
    return BlobStatus::kTruncated;
  }
  if (std::memcmp(blob.data(), kMagic.data(), kMagic.size()) != 0) {
    return BlobStatus::kBadMagic;
  }
  const Header h = decode_header(header_bytes(blob));
  if (!format_version_supported(h.format_version)) {
    return BlobStatus::kUnsupportedVersion;
  }
  if (blob.size() < h.total_bytes || h.total_bytes < kMinBlobBytes) {
    return BlobStatus::kTruncated;
  }
  if (blob.size() > h.total_bytes) {
    return BlobStatus::kSizeMismatch;
  }
  return BlobStatus::kOk;
}

BlobStatus check_integrity(std::span<const std::uint8_t> blob, const TrustedKeys& trusted,
                           Digest* digest_out) {
  const std::size_t trailer = blob.size() - kTrailerBytes;
  std::uint32_t stored_crc = 0;
  std::memcpy(&stored_crc, blob.data() + trailer + kTrailerCrcOffset, sizeof(stored_crc));
  if (crc32c(blob.first(trailer)) != stored_crc) {
    return BlobStatus::kCrcMismatch;
  }
  const Digest digest = sha256(blob.first(trailer + kTrailerDigestOffset));
  if (std::memcmp(digest.data(), blob.data() + trailer + kTrailerDigestOffset, kDigestBytes) != 0) {
    return BlobStatus::kDigestMismatch;
  }
  const Header h = decode_header(header_bytes(blob));
  const PublicKey* key = nullptr;
  for (std::size_t i = 0; i < trusted.count && i < trusted.keys.size(); ++i) {
    if (key_id(trusted.keys[i]) == h.key_id) {
      key = &trusted.keys[i];
      break;
    }
  }
  if (key == nullptr) {
    return BlobStatus::kUntrustedKey;
  }
  const auto signature = blob.subspan(trailer + kTrailerSignatureOffset).first<kSignatureBytes>();
  if (!signature_valid(digest, signature, *key)) {
    return BlobStatus::kBadSignature;
  }
  *digest_out = digest;
  return BlobStatus::kOk;
}

bool zero(std::span<const std::uint8_t> bytes) {
  for (const std::uint8_t b : bytes) {
    if (b != 0) {
      return false;
    }
  }
  return true;
}

// Every byte outside the sections (and the trailer's reserved word) is zero.
bool padding_zero(std::span<const std::uint8_t> blob, const Layout& layout,
                  std::size_t num_layers) {
  std::size_t cursor = kHeaderBytes;
  bool ok = true;
  for_each_section(layout, num_layers, [&](const Section& s) {
    ok = ok && zero(blob.subspan(cursor, s.offset - cursor));
    cursor = s.offset + s.bytes;
  });
  ok = ok && zero(blob.subspan(cursor, layout.trailer_offset - cursor));
  return ok && zero(blob.subspan(layout.trailer_offset + 4, 4));
}

mlp::ModelView make_view(std::span<const std::uint8_t> blob, const Header& h,
                         const Layout& layout) {
  mlp::ModelView view;
  view.num_layers = h.num_layers;
  view.rule = static_cast<mlp::OutputRule>(h.output_rule);
  view.precision = static_cast<mlp::Precision>(h.precision);
  view.input = mlp::InputView{tensor<float>(blob, layout.input[kInputLo]),
                              tensor<float>(blob, layout.input[kInputHi]),
                              tensor<float>(blob, layout.input[kInputMean]),
                              tensor<float>(blob, layout.input[kInputRange]), h.input_scale};
  for (std::size_t l = 0; l < h.num_layers; ++l) {
    const auto& s = layout.layers[l];
    const bool hidden = l + 1 < h.num_layers;
    mlp::LayerView& layer = view.layers[l];
    layer.inputs = h.dims[l];
    layer.outputs = h.dims[l + 1];
    if (view.precision == mlp::Precision::kInt16) {
      layer.weights16 = tensor<std::int16_t>(blob, s[kWeights]);
    } else {
      layer.weights = tensor<std::int8_t>(blob, s[kWeights]);
    }
    layer.bias = tensor<std::int32_t>(blob, s[kBias]);
    if (hidden) {
      layer.multiplier = tensor<std::int32_t>(blob, s[kParamA]);
      layer.shift = tensor<std::int32_t>(blob, s[kParamB]);
    } else {
      layer.out_scale = tensor<float>(blob, s[kParamA]);
      layer.out_offset = tensor<float>(blob, s[kParamB]);
    }
  }
  return view;
}

}  // namespace

BlobStatus peek(std::span<const std::uint8_t> blob, BlobInfo* info) {
  if (blob.size() < kHeaderBytes) {
    return BlobStatus::kTruncated;
  }
  if (std::memcmp(blob.data(), kMagic.data(), kMagic.size()) != 0) {
    return BlobStatus::kBadMagic;
  }
  info->header = decode_header(header_bytes(blob));
  if (!format_version_supported(info->header.format_version)) {
    return BlobStatus::kUnsupportedVersion;
  }
  const BlobStatus status = check_header(info->header, header_bytes(blob));
  if (status != BlobStatus::kOk) {
    return status;
  }
  info->layout = compute_layout(info->header);
  if (info->layout.total_bytes != info->header.total_bytes) {
    return BlobStatus::kLayoutMismatch;
  }
  if (blob.size() < info->layout.total_bytes) {
    return BlobStatus::kTruncated;
  }
  const Section& m = info->layout.manifest;
  info->manifest = blob.subspan(m.offset, m.bytes);
  std::memcpy(info->digest.data(), blob.data() + info->layout.trailer_offset + kTrailerDigestOffset,
              kDigestBytes);
  return BlobStatus::kOk;
}

BlobStatus verify(std::span<const std::uint8_t> blob, const TrustedKeys& trusted,
                  std::uint32_t observation_version, BlobInfo* info, mlp::ModelView* model) {
  if (reinterpret_cast<std::uintptr_t>(blob.data()) % 8 != 0) {
    return BlobStatus::kMisalignedBuffer;
  }
  if (!crypto_init()) {
    return BlobStatus::kCryptoUnavailable;
  }
  BlobStatus status = check_envelope(blob);
  if (status != BlobStatus::kOk) {
    return status;
  }
  Digest digest{};
  status = check_integrity(blob, trusted, &digest);
  if (status != BlobStatus::kOk) {
    return status;
  }
  // Authentic from here on; what follows guards against a signed but ill-formed blob (a writer
  // bug, or a key used carelessly), never against tampering.
  status = peek(blob, info);
  if (status != BlobStatus::kOk) {
    return status;
  }
  if (info->layout.total_bytes != blob.size()) {
    return BlobStatus::kLayoutMismatch;
  }
  if (!padding_zero(blob, info->layout, info->header.num_layers)) {
    return BlobStatus::kNonZeroPadding;
  }
  if (observation_version != kAnyObservation &&
      info->header.observation_version != observation_version) {
    return BlobStatus::kObservationMismatch;
  }
  info->digest = digest;
  *model = make_view(blob, info->header, info->layout);
  return mlp::validate(*model) == mlp::EngineStatus::kOk ? BlobStatus::kOk
                                                         : BlobStatus::kModelInvalid;
}

const char* to_string(LoaderState state) {
  switch (state) {
    case LoaderState::kInit:
      return "INIT";
    case LoaderState::kArmed:
      return "ARMED";
    case LoaderState::kRejected:
      return "REJECTED";
  }
  return "unknown";
}

BlobStatus Loader::check_golden(std::span<const float> inputs,
                                std::span<const std::int32_t> expected, std::size_t count) {
  const std::size_t in = engine_.input_dim();
  const std::size_t out = engine_.output_dim();
  const std::span<std::int32_t> got(golden_out_.data(), count * out);
  // All at once, then one at a time: kernels take different paths for batch 1 and larger.
  if (engine_.infer_accumulators(inputs, count, got) != mlp::EngineStatus::kOk ||
      std::memcmp(got.data(), expected.data(), got.size_bytes()) != 0) {
    return BlobStatus::kGoldenMismatch;
  }
  for (std::size_t g = 0; g < count; ++g) {
    const std::span<std::int32_t> one(golden_out_.data(), out);
    if (engine_.infer_accumulators(inputs.subspan(g * in, in), 1, one) != mlp::EngineStatus::kOk ||
        std::memcmp(one.data(), &expected[g * out], one.size_bytes()) != 0) {
      return BlobStatus::kGoldenMismatch;
    }
  }
  return BlobStatus::kOk;
}

BlobStatus Loader::load(std::span<const std::uint8_t> blob, const TrustedKeys& trusted,
                        std::uint32_t observation_version, const mlp::KernelOps& kernel,
                        std::span<std::byte> arena) {
  state_ = LoaderState::kRejected;
  engine_ = mlp::Engine();  // a rejected blob leaves no usable engine behind, not even an old one
  engine_status_ = mlp::EngineStatus::kOk;
  BlobInfo info;
  mlp::ModelView model;
  last_status_ = verify(blob, trusted, observation_version, &info, &model);
  if (last_status_ == BlobStatus::kModelInvalid) {
    engine_status_ = mlp::validate(model);
  }
  if (last_status_ != BlobStatus::kOk) {
    return last_status_;
  }
  engine_status_ = engine_.init(model, kernel, arena);
  if (engine_status_ != mlp::EngineStatus::kOk) {
    last_status_ = engine_status_ == mlp::EngineStatus::kArenaTooSmall ? BlobStatus::kArenaTooSmall
                                                                       : BlobStatus::kModelInvalid;
    return last_status_;
  }
  const std::size_t count = info.header.golden_count;
  last_status_ = check_golden(
      std::span<const float>(tensor<float>(blob, info.layout.golden_inputs),
                             count * engine_.input_dim()),
      std::span<const std::int32_t>(tensor<std::int32_t>(blob, info.layout.golden_outputs),
                                    count * engine_.output_dim()),
      count);
  if (last_status_ != BlobStatus::kOk) {
    return last_status_;
  }
  header_ = info.header;
  digest_ = info.digest;
  state_ = LoaderState::kArmed;
  return last_status_;
}

}  // namespace acas::blob
