// libFuzzer target: the structural checks behind the signature. The mutated bytes get the actual
// file size in total_bytes and the test key's id, and are then sealed (CRC-32C, digest,
// signature) with the test secret key, exactly as the blob writer does, before they are loaded:
// so the loader trusts them and every header, layout, tensor and golden-vector check is reached.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

#include "offline/export/blob_writer.h"
#include "runtime/core/blob/blob_format.h"
#include "tests/fuzz/blob_fuzz_common.h"
#include "tests/fuzz/test_signing_key.h"

namespace {

// Header offsets (schemas/blob.md).
constexpr std::size_t kTotalBytesOffset = 12;
constexpr std::size_t kKeyIdOffset = 46;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool crypto_ready = acas::blob::crypto_init();
  acas::fuzz::check(crypto_ready);
  static const acas::offline::SigningKey key = acas::fuzz::test_signing_key();
  static const acas::blob::KeyId key_id = acas::blob::key_id(key.public_key);

  std::vector<std::uint8_t> blob(data, data + size);
  if (blob.size() >= acas::blob::kMinBlobBytes && blob.size() <= UINT32_MAX) {
    const auto total = static_cast<std::uint32_t>(blob.size());
    std::memcpy(blob.data() + kTotalBytesOffset, &total, sizeof(total));  // little-endian host
    std::memcpy(blob.data() + kKeyIdOffset, key_id.data(), key_id.size());
    acas::offline::seal_blob(blob, key);
  }
  acas::fuzz::fuzz_blob(blob);
  return 0;
}
