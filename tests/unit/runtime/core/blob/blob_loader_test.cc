// The loader refuses every damaged, truncated, foreign or ill-formed blob with its own status,
// and arms only a blob that verifies and reproduces its golden vectors.
#include "runtime/core/blob/blob_loader.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "offline/common/atomic_file.h"
#include "offline/export/blob_writer.h"
#include "offline/export/signing_key.h"
#include "runtime/core/blob/crc32c.h"
#include "runtime/core/lookahead/lookahead.h"
#include "runtime/core/mlp/dispatch.h"
#include "tools/harness/random_network.h"

namespace acas::blob {
namespace {

using offline::SigningKey;

// Every test runs on a blob of the current format in each precision; the v1 and v2 blobs committed
// under tests/data are checked at the end.
class BlobLoaderTest : public ::testing::TestWithParam<mlp::Precision> {
 protected:
  bool wide() const { return GetParam() == mlp::Precision::kInt16; }

  void SetUp() override {
    key_ = offline::generate_signing_key();
    other_key_ = offline::generate_signing_key();
    trusted_.keys[0] = key_.public_key;
    trusted_.count = 1;
    model_ =
        wide() ? harness::random_network16({3, 5, 2}, 42) : harness::random_network({3, 5, 2}, 42);
    model_.observation_version = 7;
    blob_ = make_blob(key_);
    arena_.resize(config::kArenaBytes);
  }

  std::vector<std::uint8_t> make_blob(const SigningKey& key) const {
    offline::BlobContents contents;
    contents.model = &model_;
    contents.golden_inputs = {0.5F, -0.25F, 1.0F, -1.0F, 0.0F, 0.75F, 0.1F, 0.2F, -0.3F};
    contents.manifest_json = R"({"test":"blob_loader_test"})";
    return offline::write_blob(contents, key);
  }

  BlobStatus load(const std::vector<std::uint8_t>& bytes,
                  std::uint32_t observation = kAnyObservation) {
    const KernelOps* kernel = nullptr;
    EXPECT_EQ(mlp::select_kernel(nullptr, mlp::detect_cpu_features(), &kernel),
              mlp::DispatchStatus::kOk);
    // A vector's storage is aligned for any scalar type, as the loader requires.
    return loader_.load(bytes, trusted_, observation, *kernel, arena_);
  }

  Header header_of(const std::vector<std::uint8_t>& bytes) const {
    return decode_header(std::span<const std::uint8_t, kHeaderBytes>(bytes.data(), kHeaderBytes));
  }
  void put_header(std::vector<std::uint8_t>& bytes, const Header& h) const {
    encode_header(h, std::span<std::uint8_t, kHeaderBytes>(bytes.data(), kHeaderBytes));
  }

  using KernelOps = mlp::KernelOps;
  SigningKey key_;
  SigningKey other_key_;
  TrustedKeys trusted_;
  offline::QuantizedModel model_;
  std::vector<std::uint8_t> blob_;
  std::vector<std::byte> arena_;
  Loader loader_;
};

TEST_P(BlobLoaderTest, ArmsAVerifiedBlobOnEveryKernel) {
  for (std::size_t k = 0; k < mlp::kKernelCount; ++k) {
    const auto id = static_cast<mlp::KernelId>(k);
    if (!mlp::kernel_available(id, mlp::detect_cpu_features())) {
      continue;
    }
    SCOPED_TRACE(mlp::to_string(id));
    EXPECT_EQ(loader_.load(blob_, trusted_, 7, *mlp::kernel_ops(id), arena_), BlobStatus::kOk);
    EXPECT_EQ(loader_.state(), LoaderState::kArmed);
    EXPECT_EQ(loader_.header().observation_version, 7);
  }
}

TEST_P(BlobLoaderTest, InitialStateIsInit) {
  EXPECT_EQ(Loader().state(), LoaderState::kInit);
}

TEST_P(BlobLoaderTest, EverySingleBitFlipIsRejected) {
  std::vector<std::uint8_t> bytes = blob_;
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    for (int bit = 0; bit < 8; ++bit) {
      bytes[i] ^= static_cast<std::uint8_t>(1U << bit);
      const BlobStatus status = load(bytes);
      if (status == BlobStatus::kOk || loader_.state() == LoaderState::kArmed) {
        ADD_FAILURE() << "flip of bit " << bit << " of byte " << i << " accepted";
      }
      bytes[i] ^= static_cast<std::uint8_t>(1U << bit);
    }
  }
  EXPECT_EQ(load(bytes), BlobStatus::kOk);
}

TEST_P(BlobLoaderTest, EveryTruncationIsRejected) {
  for (std::size_t size = 0; size < blob_.size(); ++size) {
    // A copy of exactly `size` bytes, so ASan sees any read past the end.
    const std::vector<std::uint8_t> prefix(blob_.begin(), blob_.begin() + size);
    const BlobStatus status = load(prefix);
    EXPECT_NE(status, BlobStatus::kOk) << "size " << size;
    if (size >= kMinBlobBytes) {
      EXPECT_EQ(status, BlobStatus::kTruncated) << "size " << size;
    }
  }
}

TEST_P(BlobLoaderTest, TrailingBytesAreRejected) {
  std::vector<std::uint8_t> longer = blob_;
  longer.push_back(0);
  EXPECT_EQ(load(longer), BlobStatus::kSizeMismatch);
}

TEST_P(BlobLoaderTest, BlobSignedByAnotherKeyIsUntrusted) {
  ASSERT_EQ(load(blob_), BlobStatus::kOk);
  EXPECT_EQ(load(make_blob(other_key_)), BlobStatus::kUntrustedKey);
  EXPECT_EQ(loader_.state(), LoaderState::kRejected);
  EXPECT_FALSE(loader_.engine().initialized()) << "the earlier armed network must not survive";
  trusted_.keys[1] = other_key_.public_key;
  trusted_.count = 2;
  EXPECT_EQ(load(make_blob(other_key_)), BlobStatus::kOk);
}

TEST_P(BlobLoaderTest, TrustedKeyIdWithForeignSignatureIsBadSignature) {
  std::vector<std::uint8_t> forged = blob_;
  offline::seal_blob(forged, other_key_);  // header still names the trusted key
  EXPECT_EQ(load(forged), BlobStatus::kBadSignature);
}

TEST_P(BlobLoaderTest, EnvelopeErrorsHaveTheirOwnStatus) {
  std::vector<std::uint8_t> bytes = blob_;
  bytes[0] = 'X';
  EXPECT_EQ(load(bytes), BlobStatus::kBadMagic);
  bytes = blob_;
  Header h = header_of(bytes);
  h.format_version = kFormatVersion + 1;
  put_header(bytes, h);
  EXPECT_EQ(load(bytes), BlobStatus::kUnsupportedVersion);
  h.format_version = 0;
  put_header(bytes, h);
  EXPECT_EQ(load(bytes), BlobStatus::kUnsupportedVersion);
  bytes = blob_;
  bytes[bytes.size() - 1] ^= 1;
  EXPECT_EQ(load(bytes), BlobStatus::kBadSignature);
  bytes = blob_;
  bytes[bytes.size() - kTrailerBytes + kTrailerDigestOffset] ^= 1;
  EXPECT_EQ(load(bytes), BlobStatus::kDigestMismatch);
  bytes = blob_;
  bytes[kHeaderBytes] ^= 1;
  EXPECT_EQ(load(bytes), BlobStatus::kCrcMismatch);
}

TEST_P(BlobLoaderTest, SignedButIllFormedBlobsAreRefused) {
  auto resealed = [&](auto&& change) {
    std::vector<std::uint8_t> bytes = blob_;
    change(bytes);
    offline::seal_blob(bytes, key_);
    return load(bytes);
  };
  EXPECT_EQ(resealed([&](auto& b) {
              Header h = header_of(b);
              h.dims[1] = config::kMaxWidth + 1;
              put_header(b, h);
            }),
            BlobStatus::kDimsOverCapacity);
  EXPECT_EQ(resealed([&](auto& b) {
              Header h = header_of(b);
              h.num_layers = config::kMaxLayers + 1;
              put_header(b, h);
            }),
            BlobStatus::kDimsOverCapacity);
  EXPECT_EQ(resealed([&](auto& b) {
              Header h = header_of(b);
              h.golden_count = 0;
              put_header(b, h);
            }),
            BlobStatus::kBadGoldenCount);
  EXPECT_EQ(resealed([&](auto& b) {
              Header h = header_of(b);
              h.dims[1] = 200;  // the sections no longer add up to total_bytes
              put_header(b, h);
            }),
            BlobStatus::kLayoutMismatch);
  EXPECT_EQ(resealed([&](auto& b) { b[kHeaderBytes - 1] = 1; }), BlobStatus::kBadHeader);
  EXPECT_EQ(resealed([&](auto& b) {
              Header h = header_of(b);
              h.output_rule = 9;
              put_header(b, h);
            }),
            BlobStatus::kBadHeader);
  const Layout layout = compute_layout(header_of(blob_));
  EXPECT_EQ(resealed([&](auto& b) { b[layout.trailer_offset - 1] = 1; }),
            BlobStatus::kNonZeroPadding);
  EXPECT_EQ(resealed([&](auto& b) {
              b[layout.trailer_offset + 4] = 1;  // the trailer's reserved word
            }),
            BlobStatus::kNonZeroPadding);
  EXPECT_EQ(resealed([&](auto& b) {
              Header h = header_of(b);
              h.precision = 2;  // no such precision
              put_header(b, h);
            }),
            BlobStatus::kBadHeader);
  EXPECT_EQ(resealed([&](auto& b) {
              Header h = header_of(b);
              h.lookahead_s = lookahead::kMaxHorizonS + 1;
              put_header(b, h);
            }),
            BlobStatus::kBadHeader);
  EXPECT_EQ(resealed([&](auto& b) {
              Header h = header_of(b);
              h.lookahead_s = lookahead::kMaxHorizonS;
              put_header(b, h);
            }),
            BlobStatus::kOk);
  EXPECT_EQ(resealed([&](auto& b) {
              // -128 (int8) or -32768 (int16, the high byte of the little-endian weight) breaks
              // the kernels' bound.
              const std::size_t at = layout.layers[0][kWeights].offset + (wide() ? 1 : 0);
              b[at] = 0x80;
              if (wide()) {
                b[at - 1] = 0;
              }
            }),
            BlobStatus::kModelInvalid);
  EXPECT_EQ(loader_.engine_status(), mlp::EngineStatus::kWeightOutOfRange);
  EXPECT_EQ(resealed([&](auto& b) {
              const std::int32_t huge = mlp::max_abs_bias(GetParam()) + 1;
              std::memcpy(&b[layout.layers[0][kBias].offset], &huge, 4);
            }),
            BlobStatus::kModelInvalid);
  if (wide()) {
    // A bias within its range that lifts a row's worst-case partial sum past int32.
    EXPECT_EQ(resealed([&](auto& b) {
                const std::int32_t edge = mlp::kMaxAbsBias16;
                std::memcpy(&b[layout.layers[0][kBias].offset], &edge, 4);
                std::int16_t big = mlp::kMaxAbsWeight16;
                for (std::size_t i = 0; i < 3; ++i) {
                  std::memcpy(&b[layout.layers[0][kWeights].offset + 2 * i], &big, 2);
                }
              }),
              BlobStatus::kModelInvalid);
    EXPECT_EQ(loader_.engine_status(), mlp::EngineStatus::kAccumulatorBoundExceeded);
  }
  EXPECT_EQ(resealed([&](auto& b) { b[layout.golden_outputs.offset] ^= 1; }),
            BlobStatus::kGoldenMismatch);
  EXPECT_EQ(resealed([&](auto& b) {
              const float nan = std::numeric_limits<float>::quiet_NaN();
              std::memcpy(&b[layout.input[kInputRange].offset], &nan, 4);
            }),
            BlobStatus::kModelInvalid);
}

TEST_P(BlobLoaderTest, ObservationContractMustMatchWhenAsked) {
  EXPECT_EQ(load(blob_, 7), BlobStatus::kOk);
  EXPECT_EQ(load(blob_, 8), BlobStatus::kObservationMismatch);
}

TEST_P(BlobLoaderTest, MisalignedBufferAndSmallArenaAreReported) {
  std::vector<std::uint8_t> shifted(blob_.size() + 1);
  std::memcpy(shifted.data() + 1, blob_.data(), blob_.size());
  const KernelOps& ref = *mlp::kernel_ops(mlp::KernelId::kReference);
  EXPECT_EQ(loader_.load(std::span(shifted).subspan(1), trusted_, kAnyObservation, ref, arena_),
            BlobStatus::kMisalignedBuffer);
  std::vector<std::byte> tiny(64);
  EXPECT_EQ(loader_.load(blob_, trusted_, kAnyObservation, ref, tiny), BlobStatus::kArenaTooSmall);
}

TEST_P(BlobLoaderTest, PeekReadsTheHeaderWithoutTrust) {
  BlobInfo info;
  ASSERT_EQ(peek(blob_, &info), BlobStatus::kOk);
  EXPECT_EQ(info.header.num_layers, 2);
  EXPECT_EQ(info.header.dims[0], 3);
  EXPECT_EQ(info.header.golden_count, 3);
  EXPECT_EQ(std::string(info.manifest.begin(), info.manifest.end()),
            R"({"test":"blob_loader_test"})");
  EXPECT_EQ(info.header.key_id, key_id(key_.public_key));
}

INSTANTIATE_TEST_SUITE_P(Precisions, BlobLoaderTest,
                         ::testing::Values(mlp::Precision::kInt8, mlp::Precision::kInt16),
                         [](const ::testing::TestParamInfo<mlp::Precision>& info) {
                           return std::string(info.param == mlp::Precision::kInt16 ? "int16"
                                                                                   : "int8");
                         });

// A committed blob of an older format version still verifies, loads and reproduces its golden
// vectors on every kernel; the byte the next version gave a meaning is reserved there, and a blob
// that sets it is refused. `ours` is the field's header byte.
void expect_older_blob_loads(const std::string& name, std::uint16_t version,
                             mlp::Precision precision, std::size_t ours) {
  const std::filesystem::path dir = std::filesystem::path(ACAS_TEST_DATA_DIR) / "blob";
  const std::vector<std::uint8_t> bytes = offline::read_file(dir / (name + ".blob"));
  TrustedKeys trusted;
  trusted.keys[0] = offline::read_public_key(dir / (name + ".pub"));
  trusted.count = 1;
  BlobInfo info;
  ASSERT_EQ(peek(bytes, &info), BlobStatus::kOk);
  EXPECT_EQ(info.header.format_version, version);
  EXPECT_EQ(info.header.lookahead_s, 0);
  std::vector<std::byte> arena(config::kArenaBytes);
  for (std::size_t k = 0; k < mlp::kKernelCount; ++k) {
    const mlp::KernelOps* ops = mlp::kernel_ops(static_cast<mlp::KernelId>(k));
    if (ops == nullptr || !mlp::kernel_available(ops->id, mlp::detect_cpu_features())) {
      continue;
    }
    Loader loader;
    EXPECT_EQ(loader.load(bytes, trusted, kAnyObservation, *ops, arena), BlobStatus::kOk)
        << mlp::to_string(ops->id);
    EXPECT_EQ(loader.engine().precision(), precision);
  }
  // Re-signed under a key of the test's own, which the header must then name.
  std::vector<std::uint8_t> with_newer_field = bytes;
  const offline::SigningKey resigner = offline::generate_signing_key();
  Header h = info.header;
  h.key_id = key_id(resigner.public_key);
  encode_header(h, std::span<std::uint8_t, kHeaderBytes>(with_newer_field.data(), kHeaderBytes));
  with_newer_field[ours] = 1;
  offline::seal_blob(with_newer_field, resigner);
  trusted.keys[0] = resigner.public_key;
  Loader loader;
  EXPECT_EQ(loader.load(with_newer_field, trusted, kAnyObservation,
                        *mlp::kernel_ops(mlp::KernelId::kReference), arena),
            BlobStatus::kBadHeader);
}

// The shipped reference model before v2: v1 cannot name a precision (v2's byte 54).
TEST(BlobFormatV1, CommittedBlobStillVerifiesAndLoads) {
  expect_older_blob_loads("v1-reference", 1, mlp::Precision::kInt8, 54);
}

// The end-to-end fixture's blob before v3: v2 cannot carry a look-ahead (v3's byte 55).
TEST(BlobFormatV2, CommittedBlobStillVerifiesAndLoads) {
  expect_older_blob_loads("v2-small-int16", 2, mlp::Precision::kInt16, 55);
}

TEST(BlobStatusNames, EveryStatusHasItsOwnName) {
  std::set<std::string> names;
  const auto last = static_cast<int>(BlobStatus::kCryptoUnavailable);
  for (int s = 0; s <= last; ++s) {
    names.insert(to_string(static_cast<BlobStatus>(s)));
  }
  EXPECT_EQ(names.size(), static_cast<std::size_t>(last + 1));
  EXPECT_EQ(names.count("unknown blob status"), 0U);
}

TEST(Crc32c, KnownAnswer) {
  const char* text = "123456789";
  EXPECT_EQ(crc32c(std::span(reinterpret_cast<const std::uint8_t*>(text), 9)), 0xE3069283U);
}

TEST(PublicKeyHex, ParsesAndRejects) {
  PublicKey key;
  std::string hex(64, 'a');
  EXPECT_TRUE(parse_public_key_hex(hex, &key));
  EXPECT_EQ(key.bytes[0], 0xAA);
  EXPECT_TRUE(parse_public_key_hex(hex + "\n", &key));
  EXPECT_FALSE(parse_public_key_hex(hex.substr(1), &key));
  EXPECT_FALSE(parse_public_key_hex(hex + "x", &key));
  hex[10] = 'g';
  EXPECT_FALSE(parse_public_key_hex(hex, &key));
}

}  // namespace
}  // namespace acas::blob
