// Little-endian writer and bounds-checked reader for the toolchain's binary files (float models,
// encounter sets, training checkpoints). A reader failure names the file, the byte offset and
// what to do, in one line.
#pragma once

#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace acas::offline {

class ByteWriter {
 public:
  void bytes(const void* data, std::size_t n) {
    const auto* p = static_cast<const std::byte*>(data);
    out_.insert(out_.end(), p, p + n);
  }
  void u8(std::uint8_t v) { out_.push_back(std::byte{v}); }
  void u16(std::uint16_t v) {
    u8(static_cast<std::uint8_t>(v));
    u8(static_cast<std::uint8_t>(v >> 8));
  }
  void u32(std::uint32_t v) {
    u16(static_cast<std::uint16_t>(v));
    u16(static_cast<std::uint16_t>(v >> 16));
  }
  void u64(std::uint64_t v) {
    u32(static_cast<std::uint32_t>(v));
    u32(static_cast<std::uint32_t>(v >> 32));
  }
  void f32(float v) { u32(std::bit_cast<std::uint32_t>(v)); }
  void f64(double v) { u64(std::bit_cast<std::uint64_t>(v)); }
  void floats(const float* v, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
      f32(v[i]);
    }
  }
  // Overwrites a u32 written earlier (a length or count known only later).
  void patch_u32(std::size_t offset, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) {
      out_.at(offset + i) = std::byte{static_cast<std::uint8_t>(v >> (8 * i))};
    }
  }
  std::size_t size() const { return out_.size(); }
  std::vector<std::byte>& data() { return out_; }

 private:
  std::vector<std::byte> out_;
};

class ByteReader {
 public:
  // what: how failures name the file, e.g. "float model 'm.fmlp'"; advice: appended to every
  // failure, what the user should do about a damaged file.
  ByteReader(std::span<const std::byte> bytes, std::string what, std::string advice)
      : bytes_(bytes), what_(std::move(what)), advice_(std::move(advice)) {}

  [[noreturn]] void fail(const std::string& problem, std::size_t offset) const {
    throw std::runtime_error(what_ + ": " + problem + " (at byte offset " + std::to_string(offset) +
                             ")." + advice_);
  }
  std::size_t offset() const { return offset_; }
  std::size_t remaining() const { return bytes_.size() - offset_; }
  std::span<const std::byte> take(std::size_t n) {
    need(n);
    const std::span<const std::byte> s = bytes_.subspan(offset_, n);
    offset_ += n;
    return s;
  }
  std::uint8_t u8() {
    need(1);
    return std::to_integer<std::uint8_t>(bytes_[offset_++]);
  }
  std::uint16_t u16() {
    const std::uint16_t lo = u8();
    return static_cast<std::uint16_t>(lo | (std::uint16_t{u8()} << 8));
  }
  std::uint32_t u32() {
    const std::uint32_t lo = u16();
    return lo | (std::uint32_t{u16()} << 16);
  }
  std::uint64_t u64() {
    const std::uint64_t lo = u32();
    return lo | (std::uint64_t{u32()} << 32);
  }
  // Finite values only: every float field of our files is a physical quantity or a weight.
  float f32(const std::string& field) {
    const std::size_t at = offset_;
    const float v = std::bit_cast<float>(u32());
    if (!std::isfinite(v)) {
      fail(field + " is not a finite number", at);
    }
    return v;
  }
  double f64(const std::string& field) {
    const std::size_t at = offset_;
    const double v = std::bit_cast<double>(u64());
    if (!std::isfinite(v)) {
      fail(field + " is not a finite number", at);
    }
    return v;
  }

 private:
  void need(std::size_t n) const {
    if (bytes_.size() - offset_ < n) {
      fail("file is truncated: it ends after " + std::to_string(bytes_.size()) + " bytes", offset_);
    }
  }
  std::span<const std::byte> bytes_;
  std::string what_;
  std::string advice_;
  std::size_t offset_ = 0;
};

}  // namespace acas::offline
