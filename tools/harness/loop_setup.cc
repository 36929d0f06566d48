#include "tools/harness/loop_setup.h"

#include <stdlib.h>

#include <fstream>
#include <stdexcept>

#include "runtime/core/config/capacities.h"

namespace acas::harness {

namespace fs = std::filesystem;

BlobFiles::BlobFiles(const offline::SigningKey& key) {
  std::string pattern = (fs::temp_directory_path() / "acas-fc-files-XXXXXX").string();
  if (::mkdtemp(pattern.data()) == nullptr) {
    throw std::runtime_error("mkdtemp " + pattern + " failed");
  }
  dir_ = pattern;
  offline::write_key_files(key, dir_ / "signer");
  blob_path_ = (dir_ / "policy.blob").string();
  pubkey_path_ = (dir_ / "signer.pub").string();
}

BlobFiles::~BlobFiles() {
  std::error_code ignored;
  fs::remove_all(dir_, ignored);
}

void BlobFiles::write_blob(std::span<const std::uint8_t> bytes) const {
  const std::string temp = blob_path_ + ".tmp";
  std::ofstream(temp, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()),
             static_cast<std::streamsize>(bytes.size()));
  fs::rename(temp, blob_path_);
}

LoopStorage::LoopStorage(const BlobFiles& files, const mlp::KernelOps& kernel)
    : blob_buffer(platform::kMaxBlobBytes),
      arena(config::kArenaBytes),
      core(std::make_unique<fc::FlightCore>()) {
  options.core.timing = fc::TimingMode::kSync;
  options.blob_path = files.blob_path().c_str();
  options.pubkey_path = files.pubkey_path().c_str();
  options.kernel = &kernel;
  options.blob_buffer = blob_buffer;
  options.arena = arena;
}

}  // namespace acas::harness
