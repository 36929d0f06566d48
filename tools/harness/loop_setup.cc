#include "tools/harness/loop_setup.h"

#include <fcntl.h>
#include <stdlib.h>
#include <unistd.h>

#include <cstdio>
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
  blob_temp_path_ = blob_path_ + ".tmp";
  pubkey_path_ = (dir_ / "signer.pub").string();
}

BlobFiles::~BlobFiles() {
  std::error_code ignored;
  fs::remove_all(dir_, ignored);
}

void BlobFiles::write_blob(std::span<const std::uint8_t> bytes) const {
  const int fd = ::open(blob_temp_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  bool ok = fd >= 0;
  for (std::size_t done = 0; ok && done < bytes.size();) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    ok = n > 0;
    done += ok ? static_cast<std::size_t>(n) : 0;
  }
  ok = fd >= 0 && ::close(fd) == 0 && ok;
  if (!ok || std::rename(blob_temp_path_.c_str(), blob_path_.c_str()) != 0) {
    throw std::runtime_error("cannot write " + blob_path_);
  }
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
