// What every in-process run of the real flight loop sets up the same way: the signed blob and its
// public key as files, where acas-fc reads them, and the memory acas-fc allocates at start-up.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "offline/export/signing_key.h"
#include "runtime/core/fc/flight_core.h"
#include "runtime/core/mlp/kernel.h"
#include "runtime/platform/linux/flight_loop.h"

namespace acas::harness {

// A fresh temporary directory holding the signer's public key (written at once) and, after
// write_blob, the blob; removed with this object.
class BlobFiles {
 public:
  explicit BlobFiles(const offline::SigningKey& key);
  ~BlobFiles();
  BlobFiles(const BlobFiles&) = delete;
  BlobFiles& operator=(const BlobFiles&) = delete;

  // Written aside and renamed into place: a running loop never reads half a file. System calls
  // only, no heap: the soak replaces the blob while the no-allocation trap is set. Throws
  // std::runtime_error (after which the heap is used) when a call fails.
  void write_blob(std::span<const std::uint8_t> bytes) const;

  const std::filesystem::path& dir() const { return dir_; }
  const std::string& blob_path() const { return blob_path_; }
  const std::string& pubkey_path() const { return pubkey_path_; }

 private:
  std::filesystem::path dir_;
  std::string blob_path_;
  std::string blob_temp_path_;
  std::string pubkey_path_;
};

// acas-fc's start-up allocations (blob buffer, arena, flight core: on the heap, before the loop
// runs, so the loop itself allocates nothing) and the options of a sync-mode run of `files` on
// `kernel`. `files` must outlive it: the options point at its paths.
struct LoopStorage {
  LoopStorage(const BlobFiles& files, const mlp::KernelOps& kernel);

  std::vector<std::uint8_t> blob_buffer;
  std::vector<std::byte> arena;
  std::unique_ptr<fc::FlightCore> core;
  platform::FlightLoopOptions options;
};

}  // namespace acas::harness
