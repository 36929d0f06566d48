// Verifies a signed weight blob and arms the int8 engine with it. Nothing is trusted before it is
// checked: size, magic and version first, then the CRC, the digest, the key and the signature,
// and only then the header is parsed, the tensors are range-checked, copied into the caller's
// arena, and the golden vectors are run through the dispatched kernel. Nothing allocates.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "runtime/core/blob/blob_format.h"
#include "runtime/core/blob/blob_status.h"
#include "runtime/core/blob/signature.h"
#include "runtime/core/mlp/engine.h"

namespace acas::blob {

// Accept any observation contract version (tools that only inspect or replay a network).
inline constexpr std::uint32_t kAnyObservation = 0xFFFFFFFFU;

struct BlobInfo {
  Header header;
  Layout layout;
  Digest digest{};
  std::span<const std::uint8_t> manifest;  // into the caller's blob bytes
};

// Integrity and authenticity, then structure: on kOk `info` is filled and `model` views the
// tensors inside `blob` (which must stay alive and 8-byte aligned while the view is used).
BlobStatus verify(std::span<const std::uint8_t> blob, const TrustedKeys& trusted,
                  std::uint32_t observation_version, BlobInfo* info, mlp::ModelView* model);

// Reads what the header says without any trust: for inspecting a file that may be bad.
BlobStatus peek(std::span<const std::uint8_t> blob, BlobInfo* info);

enum class LoaderState : std::uint8_t { kInit, kArmed, kRejected };
const char* to_string(LoaderState state);

class Loader {
 public:
  // Verifies `blob`, initialises the engine on `kernel` in `arena` and checks the golden vectors
  // (batched and one at a time, so both kernel paths are exercised). Only on kOk is the state
  // ARMED; on any failure it is REJECTED and the engine must not be used. The blob bytes may be
  // discarded once this returns.
  BlobStatus load(std::span<const std::uint8_t> blob, const TrustedKeys& trusted,
                  std::uint32_t observation_version, const mlp::KernelOps& kernel,
                  std::span<std::byte> arena);

  LoaderState state() const { return state_; }
  BlobStatus last_status() const { return last_status_; }
  // The engine's reason when last_status() is kModelInvalid or kArenaTooSmall.
  mlp::EngineStatus engine_status() const { return engine_status_; }
  const Header& header() const { return header_; }
  const Digest& digest() const { return digest_; }
  mlp::Engine& engine() { return engine_; }

 private:
  BlobStatus check_golden(std::span<const float> inputs, std::span<const std::int32_t> expected,
                          std::size_t count);

  mlp::Engine engine_;
  LoaderState state_ = LoaderState::kInit;
  BlobStatus last_status_ = BlobStatus::kOk;
  mlp::EngineStatus engine_status_ = mlp::EngineStatus::kOk;
  Header header_;
  Digest digest_{};
  std::array<std::int32_t, config::kMaxGoldenVectors * config::kMaxWidth> golden_out_{};
};

}  // namespace acas::blob
