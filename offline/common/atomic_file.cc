#include "offline/common/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace acas::offline {
namespace {

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& step, int error) {
  throw std::runtime_error("cannot write '" + path.string() + "': " + step +
                           " failed: " + std::strerror(error));
}

// Closes the descriptor and removes the temporary unless released (i.e. renamed into place).
class TempFile {
 public:
  TempFile(int fd, std::string path) : fd_(fd), path_(std::move(path)) {}
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  ~TempFile() {
    if (fd_ >= 0) {
      ::close(fd_);
    }
    if (!released_) {
      ::unlink(path_.c_str());
    }
  }
  int fd() const { return fd_; }
  const std::string& path() const { return path_; }
  int close() {
    const int rc = ::close(fd_);
    fd_ = -1;
    return rc;
  }
  void release() { released_ = true; }

 private:
  int fd_;
  std::string path_;
  bool released_ = false;
};

}  // namespace

void write_file_atomically(const std::filesystem::path& path, std::span<const std::byte> bytes,
                           mode_t mode) {
  const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : ".";
  std::string pattern = (dir / (path.filename().string() + ".tmp.XXXXXX")).string();
  std::vector<char> name(pattern.begin(), pattern.end());
  name.push_back('\0');
  const int fd = ::mkstemp(name.data());
  if (fd < 0) {
    fail(path, "creating a temporary file in '" + dir.string() + "'", errno);
  }
  TempFile temp(fd, name.data());
  std::size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t n = ::write(temp.fd(), bytes.data() + written, bytes.size() - written);
    if (n < 0) {
      if (errno == EINTR) {
        continue;
      }
      fail(path, "writing " + temp.path(), errno);
    }
    written += static_cast<std::size_t>(n);
  }
  // mkstemp creates 0600; set the caller's mode before the file becomes visible.
  if (::fchmod(temp.fd(), mode) != 0) {
    fail(path, "chmod of " + temp.path(), errno);
  }
  if (::fsync(temp.fd()) != 0) {
    fail(path, "fsync of " + temp.path(), errno);
  }
  if (temp.close() != 0) {
    fail(path, "close of " + temp.path(), errno);
  }
  if (::rename(temp.path().c_str(), path.c_str()) != 0) {
    fail(path, "rename from " + temp.path(), errno);
  }
  temp.release();
  const int dir_fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (dir_fd >= 0) {
    const int rc = ::fsync(dir_fd);
    const int error = errno;
    ::close(dir_fd);
    if (rc != 0) {
      fail(path, "fsync of directory " + dir.string(), error);
    }
  }
}

void write_file_atomically(const std::filesystem::path& path, std::string_view text, mode_t mode) {
  write_file_atomically(path, std::as_bytes(std::span(text.data(), text.size())), mode);
}

std::vector<std::uint8_t> read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw std::runtime_error("cannot open '" + path.string() + "': " + std::strerror(errno));
  }
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                  std::istreambuf_iterator<char>());
  if (in.bad()) {
    throw std::runtime_error("cannot read '" + path.string() + "': " + std::strerror(errno));
  }
  return bytes;
}

}  // namespace acas::offline
