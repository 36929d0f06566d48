#include "offline/onnx/onnx_wire.h"

#include <bit>
#include <stdexcept>

namespace acas::offline {
namespace {

constexpr const char* kTruncated =
    "the message runs past the end of its bytes; the file is truncated or not an ONNX model";

const char* wire_type_name(WireType type) {
  switch (type) {
    case WireType::kVarint:
      return "varint";
    case WireType::kFixed64:
      return "64-bit";
    case WireType::kLength:
      return "length-delimited";
    case WireType::kFixed32:
      return "32-bit";
  }
  return "unknown";
}

}  // namespace

std::vector<float> le_floats(std::span<const std::uint8_t> bytes) {
  std::vector<float> out;
  out.reserve(bytes.size() / 4);
  for (std::size_t i = 0; i + 4 <= bytes.size(); i += 4) {
    std::uint32_t bits = 0;
    for (std::size_t b = 0; b < 4; ++b) {
      bits |= std::uint32_t{bytes[i + b]} << (8 * b);
    }
    out.push_back(std::bit_cast<float>(bits));
  }
  return out;
}

void append_le_floats(std::vector<std::uint8_t>& out, std::span<const float> values) {
  for (const float v : values) {
    const auto bits = std::bit_cast<std::uint32_t>(v);
    for (int i = 0; i < 4; ++i) {
      out.push_back(static_cast<std::uint8_t>(bits >> (8 * i)));
    }
  }
}

void WireReader::fail(std::size_t offset, const std::string& what) const {
  throw std::runtime_error(source_ + ": byte " + std::to_string(base_ + offset) + ": " + what);
}

std::uint64_t WireReader::varint(std::size_t& at) const {
  const std::size_t start = at;
  std::uint64_t value = 0;
  for (int shift = 0; shift < 64; shift += 7) {
    if (at >= bytes_.size()) {
      fail(start, kTruncated);
    }
    const std::uint8_t byte = bytes_[at++];
    value |= std::uint64_t{byte & 0x7FU} << shift;
    if ((byte & 0x80U) == 0) {
      return value;
    }
  }
  fail(start, "a varint longer than 10 bytes; the file is not an ONNX model");
}

bool WireReader::next(WireField& field) {
  if (at_ == bytes_.size()) {
    return false;
  }
  field = WireField{};
  field.offset = base_ + at_;
  const std::size_t tag_at = at_;
  const std::uint64_t tag = varint(at_);
  const std::uint64_t number = tag >> 3;
  if (number == 0 || number > 0x1FFFFFFFU) {
    fail(tag_at, "field number " + std::to_string(number) +
                     " is outside protobuf's range; the file is not an ONNX model");
  }
  field.number = static_cast<std::uint32_t>(number);
  const auto type = static_cast<std::uint8_t>(tag & 7U);
  auto fixed = [&](std::size_t width) {
    if (bytes_.size() - at_ < width) {
      fail(tag_at, kTruncated);
    }
    for (std::size_t i = 0; i < width; ++i) {
      field.value |= std::uint64_t{bytes_[at_ + i]} << (8 * i);
    }
    at_ += width;
  };
  switch (type) {
    case 0:
      field.type = WireType::kVarint;
      field.value = varint(at_);
      break;
    case 1:
      field.type = WireType::kFixed64;
      fixed(8);
      break;
    case 2: {
      field.type = WireType::kLength;
      const std::uint64_t length = varint(at_);
      if (length > bytes_.size() - at_) {
        fail(tag_at, kTruncated);
      }
      field.data = bytes_.subspan(at_, static_cast<std::size_t>(length));
      at_ += static_cast<std::size_t>(length);
      break;
    }
    case 5:
      field.type = WireType::kFixed32;
      fixed(4);
      break;
    default:
      fail(tag_at, "wire type " + std::to_string(type) + " of field " + std::to_string(number) +
                       " is not used by ONNX (groups or garbage); the file is not an ONNX model");
  }
  return true;
}

WireReader WireReader::nested(const WireField& field) const {
  expect(field, WireType::kLength);
  return WireReader(field.data, source_,
                    base_ + static_cast<std::size_t>(field.data.data() - bytes_.data()));
}

void WireReader::expect(const WireField& field, WireType type) const {
  if (field.type != type) {
    fail(field.offset - base_, "field " + std::to_string(field.number) + " is " +
                                   wire_type_name(field.type) + ", expected " +
                                   wire_type_name(type) + "; the file is not an ONNX model");
  }
}

std::string WireReader::text(const WireField& field) const {
  expect(field, WireType::kLength);
  return {field.data.begin(), field.data.end()};
}

std::int64_t WireReader::int64(const WireField& field) const {
  expect(field, WireType::kVarint);
  return static_cast<std::int64_t>(field.value);
}

float WireReader::float32(const WireField& field) const {
  expect(field, WireType::kFixed32);
  return std::bit_cast<float>(static_cast<std::uint32_t>(field.value));
}

void WireReader::append_int64s(const WireField& field, std::vector<std::int64_t>& out) const {
  if (field.type != WireType::kLength) {
    out.push_back(int64(field));
    return;
  }
  WireReader packed = nested(field);
  std::size_t at = 0;
  while (at < packed.bytes_.size()) {
    out.push_back(static_cast<std::int64_t>(packed.varint(at)));
  }
}

void WireReader::append_floats(const WireField& field, std::vector<float>& out) const {
  if (field.type != WireType::kLength) {
    out.push_back(float32(field));
    return;
  }
  if (field.data.size() % 4 != 0) {
    fail(field.offset - base_, "packed floats of " + std::to_string(field.data.size()) +
                                   " bytes, not a multiple of 4; the file is corrupt");
  }
  const std::vector<float> values = le_floats(field.data);
  out.insert(out.end(), values.begin(), values.end());
}

void WireWriter::raw_varint(std::uint64_t value) {
  while (value >= 0x80U) {
    out_.push_back(static_cast<std::uint8_t>(value | 0x80U));
    value >>= 7;
  }
  out_.push_back(static_cast<std::uint8_t>(value));
}

void WireWriter::tag(std::uint32_t number, WireType type) {
  raw_varint((std::uint64_t{number} << 3) | static_cast<std::uint8_t>(type));
}

void WireWriter::varint(std::uint32_t number, std::uint64_t value) {
  tag(number, WireType::kVarint);
  raw_varint(value);
}

void WireWriter::float32(std::uint32_t number, float value) {
  tag(number, WireType::kFixed32);
  append_le_floats(out_, std::span<const float>(&value, 1));
}

void WireWriter::bytes(std::uint32_t number, std::span<const std::uint8_t> data) {
  tag(number, WireType::kLength);
  raw_varint(data.size());
  out_.insert(out_.end(), data.begin(), data.end());
}

void WireWriter::text(std::uint32_t number, std::string_view value) {
  tag(number, WireType::kLength);
  raw_varint(value.size());
  out_.insert(out_.end(), value.begin(), value.end());
}

}  // namespace acas::offline
