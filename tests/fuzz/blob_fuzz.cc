// libFuzzer target: the weight blob verifier and loader on arbitrary bytes. Mutations rarely keep
// a valid signature, so this mostly fuzzes the checks before it (size, magic, version, CRC,
// digest, key, signature); blob_resealed_fuzz covers the parsing behind it.
#include <cstddef>
#include <cstdint>
#include <span>

#include "tests/fuzz/blob_fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  acas::fuzz::fuzz_blob(std::span(data, size));
  return 0;
}
