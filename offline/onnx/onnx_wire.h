// The protobuf wire format (protobuf.dev/programming-guides/encoding), as much of it as the ONNX
// messages of an MLP need: a bounds-checked field reader and a field writer. It knows nothing of
// ONNX; onnx_proto.h maps field numbers to ONNX's messages.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace acas::offline {

// Little-endian float32 arrays, as in packed float fields and ONNX raw_data. `bytes` holds a
// multiple of 4 bytes (callers check, to name what is wrong).
std::vector<float> le_floats(std::span<const std::uint8_t> bytes);
void append_le_floats(std::vector<std::uint8_t>& out, std::span<const float> values);

enum class WireType : std::uint8_t { kVarint = 0, kFixed64 = 1, kLength = 2, kFixed32 = 5 };

struct WireField {
  std::uint32_t number = 0;
  WireType type = WireType::kVarint;
  std::uint64_t value = 0;             // kVarint, kFixed64, kFixed32
  std::span<const std::uint8_t> data;  // kLength
  std::size_t offset = 0;              // of the field's tag, from the start of the file
};

// Reads the fields of one message in order. Every failure throws std::runtime_error
// "<source>: byte <offset>: <what>; <advice>", with the offset counted from the file's start.
class WireReader {
 public:
  WireReader(std::span<const std::uint8_t> bytes, std::string source, std::size_t base_offset = 0)
      : bytes_(bytes), source_(std::move(source)), base_(base_offset) {}

  // The next field, or false at the end of the message.
  bool next(WireField& field);

  // The fields of a length-delimited field, read as a message of their own.
  WireReader nested(const WireField& field) const;

  [[noreturn]] void fail(std::size_t offset, const std::string& what) const;

  // Typed views of a field; each throws if the field has another wire type.
  std::string text(const WireField& field) const;
  std::int64_t int64(const WireField& field) const;
  float float32(const WireField& field) const;
  // A repeated scalar field, packed (one kLength field) or not (one field per value).
  void append_int64s(const WireField& field, std::vector<std::int64_t>& out) const;
  void append_floats(const WireField& field, std::vector<float>& out) const;

 private:
  std::uint64_t varint(std::size_t& at) const;
  void expect(const WireField& field, WireType type) const;

  std::span<const std::uint8_t> bytes_;
  std::string source_;
  std::size_t base_ = 0;
  std::size_t at_ = 0;
};

// Appends fields to a message. Nested messages are written to their own writer first, then
// added with message(), since their length precedes them on the wire.
class WireWriter {
 public:
  void varint(std::uint32_t number, std::uint64_t value);
  void int64(std::uint32_t number, std::int64_t value) {
    varint(number, static_cast<std::uint64_t>(value));
  }
  void float32(std::uint32_t number, float value);
  void bytes(std::uint32_t number, std::span<const std::uint8_t> data);
  void text(std::uint32_t number, std::string_view value);
  void message(std::uint32_t number, const WireWriter& nested) { bytes(number, nested.out_); }

  const std::vector<std::uint8_t>& data() const { return out_; }

 private:
  void tag(std::uint32_t number, WireType type);
  void raw_varint(std::uint64_t value);

  std::vector<std::uint8_t> out_;
};

}  // namespace acas::offline
