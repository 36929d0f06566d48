// Why a weight blob was refused. Each failure has its own code so that the status frame and the
// tools can say exactly what is wrong with a file.
#pragma once

#include <cstdint>

namespace acas::blob {

enum class BlobStatus : std::uint8_t {
  kOk,
  kTruncated,            // shorter than the header and trailer, or than total_bytes says
  kBadMagic,             // not a weight blob
  kUnsupportedVersion,   // a format version this runtime does not read
  kSizeMismatch,         // longer than total_bytes says
  kCrcMismatch,          // corrupted
  kDigestMismatch,       // corrupted or altered after signing
  kUntrustedKey,         // signed by a key this flight computer does not trust
  kBadSignature,         // the signature does not verify under the trusted key
  kBadHeader,            // reserved field not zero, unknown output rule
  kDimsOverCapacity,     // layers or widths beyond config/capacities.h
  kBadGoldenCount,       // no golden vectors, or more than kMaxGoldenVectors
  kManifestTooLarge,     // over kMaxManifestBytes
  kLayoutMismatch,       // total_bytes differs from what the dimensions imply
  kNonZeroPadding,       // bytes between sections must be zero: nothing hides in a blob
  kObservationMismatch,  // trained for another observation contract than this runtime builds
  kMisalignedBuffer,     // the caller's copy of the blob is not 8-byte aligned
  kModelInvalid,         // a tensor value the engine refuses (see the engine status)
  kArenaTooSmall,        // the network does not fit the arena given
  kGoldenMismatch,       // the kernel here does not reproduce the exporter's exact outputs
  kCryptoUnavailable,    // libsodium failed to initialise
};

const char* to_string(BlobStatus status);

}  // namespace acas::blob
