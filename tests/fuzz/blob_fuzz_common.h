// What both blob fuzzers do with one candidate blob: peek at it without trust, then verify and
// load it against the fixed test key on the reference kernel in a static arena, and, if it arms,
// run one inference. Any crash, sanitizer report or broken invariant (__builtin_trap) is a bug.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <span>
#include <vector>

#include "runtime/core/blob/blob_loader.h"
#include "runtime/core/config/capacities.h"
#include "runtime/core/mlp/kernel.h"
#include "tests/fuzz/test_key.h"

namespace acas::fuzz {

inline void check(bool condition) {
  if (!condition) {
    __builtin_trap();
  }
}

inline void fuzz_blob(std::span<const std::uint8_t> input) {
  static const bool crypto_ready = blob::crypto_init();
  check(crypto_ready);
  static const blob::TrustedKeys trusted = test_trusted_keys();
  alignas(config::kAlignment) static std::byte arena[config::kArenaBytes];

  // The loader requires 8-byte alignment; libFuzzer's buffer has none guaranteed. The copy is
  // exactly input.size() bytes long, so ASan sees any read past the end.
  std::vector<std::uint64_t> words((input.size() + 7) / 8);
  std::span<std::uint8_t> bytes(reinterpret_cast<std::uint8_t*>(words.data()), input.size());
  if (!input.empty()) {
    std::memcpy(bytes.data(), input.data(), input.size());
  }

  blob::BlobInfo info;
  const blob::BlobStatus peeked = blob::peek(bytes, &info);
  check(blob::to_string(peeked) != nullptr);
  if (peeked == blob::BlobStatus::kOk) {
    check(info.manifest.empty() ||
          (info.manifest.data() >= bytes.data() &&
           info.manifest.data() + info.manifest.size() <= bytes.data() + bytes.size()));
  }

  const mlp::KernelOps* kernel = mlp::kernel_ops(mlp::KernelId::kReference);
  check(kernel != nullptr);
  auto loader = std::make_unique<blob::Loader>();
  const blob::BlobStatus status =
      loader->load(bytes, trusted, blob::kAnyObservation, *kernel, std::span(arena));
  check(blob::to_string(status) != nullptr);
  check(loader->last_status() == status);
  if (status != blob::BlobStatus::kOk) {
    check(loader->state() == blob::LoaderState::kRejected);
    return;
  }
  check(loader->state() == blob::LoaderState::kArmed);
  // The blob bytes may be discarded once load returns: poison them so a dangling view shows.
  std::memset(bytes.data(), 0xA5, bytes.size());
  mlp::Engine& engine = loader->engine();
  std::vector<float> inputs(engine.input_dim(), 0.5F);
  std::vector<float> q(engine.output_dim());
  check(engine.infer(inputs, 1, q) == mlp::EngineStatus::kOk);
}

}  // namespace acas::fuzz
