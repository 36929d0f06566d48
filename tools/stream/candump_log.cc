#include "tools/stream/candump_log.h"

#include <algorithm>
#include <array>
#include <cstdio>
#include <optional>
#include <span>
#include <stdexcept>

#include "offline/common/atomic_file.h"

namespace acas::offline {

namespace {

constexpr std::size_t kStandardIdDigits = 3;
constexpr std::size_t kExtendedIdDigits = 8;
constexpr std::size_t kXlPriorityDigits = 5;  // CAN XL: VCID (2) and priority (3)
constexpr std::size_t kMicroDigits = 6;
constexpr std::size_t kMaxSecondDigits = 19;  // always fits std::uint64_t
constexpr std::size_t kMaxFdBytes = 64;
constexpr std::size_t kMaxXlBytes = 2048;
constexpr std::size_t kMaxQuotedChars = 100;
constexpr std::uint32_t kFlagBits = 0xE000'0000U;  // CAN_EFF_FLAG, CAN_RTR_FLAG, CAN_ERR_FLAG

// A malformed line: what is wrong with it, for the caller to place.
struct LineError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::optional<std::uint8_t> nibble(char c) {
  if (c >= '0' && c <= '9') {
    return static_cast<std::uint8_t>(c - '0');
  }
  if (c >= 'A' && c <= 'F') {
    return static_cast<std::uint8_t>(c - 'A' + 10);
  }
  if (c >= 'a' && c <= 'f') {
    return static_cast<std::uint8_t>(c - 'a' + 10);
  }
  return std::nullopt;
}

bool is_space(char c) {
  return c == ' ' || c == '\t';
}

std::uint32_t parse_hex_id(std::string_view digits) {
  std::uint32_t value = 0;
  for (const char c : digits) {
    const auto v = nibble(c);
    if (!v) {
      throw LineError("identifier '" + std::string(digits) + "' is not hexadecimal");
    }
    value = value << 4U | *v;
  }
  return value;
}

// Hex byte pairs, each optionally preceded by lib.c's '.' separator, up to `max_bytes`; returns
// the count and stops at the first character that starts no pair (the caller checks the rest).
std::size_t parse_data(std::string_view text, std::size_t& pos, std::size_t max_bytes,
                       std::span<std::uint8_t> out) {
  std::size_t count = 0;
  while (pos < text.size()) {
    std::size_t at = pos;
    if (text[at] == '.') {
      ++at;
    }
    const auto hi = at < text.size() ? nibble(text[at]) : std::nullopt;
    if (!hi) {
      if (at != pos && at < text.size()) {
        throw LineError("'.' not followed by a data byte");
      }
      pos = at;
      break;
    }
    const auto lo = at + 1 < text.size() ? nibble(text[at + 1]) : std::nullopt;
    if (!lo) {
      throw LineError("data has an odd number of hex digits or a non-hex digit");
    }
    if (count == max_bytes) {
      throw LineError("more than " + std::to_string(max_bytes) + " data bytes");
    }
    if (count < out.size()) {
      out[count] = static_cast<std::uint8_t>(*hi << 4U | *lo);
    }
    ++count;
    pos = at + 2;
  }
  return count;
}

void expect_end(std::string_view text, std::size_t pos, const char* what) {
  if (pos != text.size()) {
    throw LineError(std::string("unexpected '") + std::string(text.substr(pos)) + "' after " +
                    what);
  }
}

// "_X" after 8 classic data bytes: the raw DLC 9..15 (lib.c's CC_DLC_DELIM); nothing else.
void skip_raw_dlc(std::string_view text, std::size_t& pos, std::size_t bytes) {
  if (pos < text.size() && text[pos] == '_') {
    const auto dlc = pos + 1 < text.size() ? nibble(text[pos + 1]) : std::nullopt;
    if (bytes != can::kMaxDataBytes || !dlc || *dlc <= can::kMaxDataBytes) {
      throw LineError("a raw DLC '_X' needs 8 data bytes and X in 9..F");
    }
    pos += 2;
  }
}

enum class Parsed : std::uint8_t { kEntry, kRemote, kFd, kXl };

// The frame column: "ID#DATA" and its variants.
Parsed parse_frame(std::string_view token, LogEntry& entry) {
  const std::size_t hash = token.find('#');
  if (hash == std::string_view::npos) {
    throw LineError("no '#' between identifier and data");
  }
  const std::string_view id_digits = token.substr(0, hash);
  const std::uint32_t id = parse_hex_id(id_digits);
  std::size_t pos = hash + 1;
  if (id_digits.size() == kXlPriorityDigits) {
    // "PPPPP#FF:SS:AAAAAAAA#DATA": checked only as far as needed to skip it.
    const std::size_t second = token.find('#', pos);
    if (second == std::string_view::npos || second - pos != 14 || token[pos + 2] != ':' ||
        token[pos + 5] != ':') {
      throw LineError("malformed CAN XL frame");
    }
    pos = second + 1;
    std::array<std::uint8_t, 0> none{};
    parse_data(token, pos, kMaxXlBytes, none);
    expect_end(token, pos, "the CAN XL data");
    return Parsed::kXl;
  }
  if (id_digits.size() == kStandardIdDigits) {
    entry.kind = LogFrameKind::kStandard;
    entry.frame.id = id;
  } else if (id_digits.size() == kExtendedIdDigits) {
    if ((id & kCanErrFlag) != 0) {
      entry.kind = LogFrameKind::kError;
      entry.frame.id = id & ~kCanErrFlag;
    } else {
      entry.kind = LogFrameKind::kExtended;
      entry.frame.id = id;
    }
    if ((entry.frame.id & kFlagBits) != 0) {
      throw LineError("identifier " + std::string(id_digits) + " is over 29 bits");
    }
  } else {
    throw LineError("identifier of " + std::to_string(id_digits.size()) +
                    " hex digits (3 for 11-bit, 8 for 29-bit or error frames)");
  }
  if (pos < token.size() && (token[pos] == 'R' || token[pos] == 'r')) {
    if (entry.kind == LogFrameKind::kError) {
      throw LineError("an error frame cannot be a remote frame");
    }
    ++pos;
    if (pos < token.size() && token[pos] != '_') {
      const auto len = nibble(token[pos]);
      if (!len || *len > can::kMaxDataBytes) {
        throw LineError("remote frame length must be 0..8");
      }
      ++pos;
      skip_raw_dlc(token, pos, *len);
    }
    expect_end(token, pos, "the remote frame");
    return Parsed::kRemote;
  }
  if (pos < token.size() && token[pos] == '#') {
    if (pos + 1 >= token.size() || !nibble(token[pos + 1])) {
      throw LineError("CAN FD frame without its flags digit after '##'");
    }
    pos += 2;
    std::array<std::uint8_t, 0> none{};
    parse_data(token, pos, kMaxFdBytes, none);
    expect_end(token, pos, "the CAN FD data");
    return Parsed::kFd;
  }
  const std::size_t bytes = parse_data(token, pos, can::kMaxDataBytes, entry.frame.data);
  skip_raw_dlc(token, pos, bytes);
  expect_end(token, pos, "the data");
  entry.frame.dlc = static_cast<std::uint8_t>(bytes);
  return Parsed::kEntry;
}

// "(SECONDS.MICROS)" at the start of `line`; returns the position after ')'.
std::size_t parse_timestamp(std::string_view line, LogEntry& entry) {
  const std::size_t dot = line.find('.');
  const std::size_t close = line.find(')');
  if (dot == std::string_view::npos || close == std::string_view::npos || dot > close) {
    throw LineError("timestamp is not '(SECONDS.MICROS)'");
  }
  const std::string_view seconds = line.substr(1, dot - 1);
  const std::string_view micros = line.substr(dot + 1, close - dot - 1);
  if (seconds.empty() || seconds.size() > kMaxSecondDigits || micros.size() != kMicroDigits) {
    throw LineError("timestamp is not '(SECONDS.MICROS)' with 6 digits of microseconds");
  }
  std::uint64_t s = 0;
  for (const char c : seconds) {
    if (c < '0' || c > '9') {
      throw LineError("timestamp seconds are not decimal");
    }
    s = s * 10 + static_cast<std::uint64_t>(c - '0');
  }
  std::uint32_t us = 0;
  for (const char c : micros) {
    if (c < '0' || c > '9') {
      throw LineError("timestamp microseconds are not decimal");
    }
    us = us * 10 + static_cast<std::uint32_t>(c - '0');
  }
  entry.seconds = s;
  entry.micros = us;
  return close + 1;
}

// The next white-space separated column, or empty at the end of the line.
std::string_view next_column(std::string_view line, std::size_t& pos) {
  while (pos < line.size() && is_space(line[pos])) {
    ++pos;
  }
  const std::size_t begin = pos;
  while (pos < line.size() && !is_space(line[pos])) {
    ++pos;
  }
  return line.substr(begin, pos - begin);
}

Parsed parse_line(std::string_view line, LogEntry& entry) {
  std::size_t pos = parse_timestamp(line, entry);
  if (pos >= line.size() || !is_space(line[pos])) {
    throw LineError("no space after the timestamp");
  }
  const std::string_view interface = next_column(line, pos);
  // As the kernel names interfaces (dev_valid_name): printable, no '/' or ':'. A name we could
  // not write back as read would make a replayed log differ from the one recorded.
  const bool valid_chars = std::all_of(interface.begin(), interface.end(), [](char c) {
    return c > ' ' && c < 0x7F && c != '/' && c != ':';
  });
  if (interface.empty() || interface.size() > kMaxInterfaceNameChars || !valid_chars) {
    throw LineError("interface name must be 1..15 printable characters without '/' or ':'");
  }
  const std::string_view frame = next_column(line, pos);
  if (frame.empty()) {
    throw LineError("no frame after the interface");
  }
  const std::string_view direction = next_column(line, pos);
  if (!direction.empty() && direction != "T" && direction != "R" && direction != "t" &&
      direction != "r") {
    throw LineError("unexpected '" + std::string(direction) + "' after the frame (only T or R)");
  }
  if (!next_column(line, pos).empty()) {
    throw LineError("unexpected text after the frame");
  }
  entry.interface = std::string(interface);
  return parse_frame(frame, entry);
}

// The line as the message shows it: a byte that is not printable as \xHH, so the message stays
// one readable line whatever the file holds.
std::string quoted(std::string_view line) {
  std::string out = "'";
  for (const char c : line.substr(0, kMaxQuotedChars)) {
    if (c >= ' ' && c < 0x7F) {
      out += c;
    } else {
      std::array<char, 5> escaped{};
      (void)std::snprintf(escaped.data(), escaped.size(), "\\x%02X",
                          static_cast<unsigned>(static_cast<unsigned char>(c)));
      out += escaped.data();
    }
  }
  return out + (line.size() > kMaxQuotedChars ? "...'" : "'");
}

}  // namespace

const char* to_string(LogFrameKind kind) {
  switch (kind) {
    case LogFrameKind::kExtended:
      return "extended";
    case LogFrameKind::kStandard:
      return "standard";
    case LogFrameKind::kError:
      return "error";
  }
  return "unknown";
}

CandumpLog parse_candump_log(std::string_view text, const std::string& source) {
  CandumpLog log;
  std::size_t line_number = 0;
  std::size_t begin = 0;
  while (begin < text.size()) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string_view::npos) {
      end = text.size();
    }
    std::string_view line = text.substr(begin, end - begin);
    begin = end + 1;
    ++line_number;
    if (!line.empty() && line.back() == '\r') {
      line.remove_suffix(1);
    }
    if (line.empty() || line.front() != '(') {
      ++log.comments;
      continue;
    }
    LogEntry entry;
    Parsed parsed = Parsed::kEntry;
    try {
      parsed = parse_line(line, entry);
    } catch (const LineError& e) {
      throw std::runtime_error(source + ":" + std::to_string(line_number) + ": " + e.what() +
                               ", in " + quoted(line) +
                               " (expected '(SECONDS.MICROS) IFACE ID#DATA' as candump -L writes)");
    }
    switch (parsed) {
      case Parsed::kEntry:
        log.entries.push_back(std::move(entry));
        break;
      case Parsed::kRemote:
        ++log.remote;
        break;
      case Parsed::kFd:
        ++log.fd;
        break;
      case Parsed::kXl:
        ++log.xl;
        break;
    }
  }
  return log;
}

CandumpLog read_candump_log(const std::filesystem::path& path) {
  const std::vector<std::uint8_t> bytes = read_file(path);
  return parse_candump_log(
      std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()), path.string());
}

std::string format_candump_line(const LogEntry& entry) {
  const can::Frame& f = entry.frame;
  if (entry.micros > 999'999U) {
    throw std::invalid_argument("candump line: microseconds " + std::to_string(entry.micros) +
                                " over 999999");
  }
  if (entry.interface.empty() || entry.interface.size() > kMaxInterfaceNameChars ||
      entry.interface.find_first_of(" \t\r\n") != std::string::npos) {
    throw std::invalid_argument("candump line: interface name '" + entry.interface +
                                "' must be 1..15 characters without white space");
  }
  if (f.dlc > can::kMaxDataBytes) {
    throw std::invalid_argument("candump line: " + std::to_string(f.dlc) + " data bytes");
  }
  const std::uint32_t max_id =
      entry.kind == LogFrameKind::kStandard ? kMaxStandardId : can::kMaxExtendedId;
  if (f.id > max_id) {
    throw std::invalid_argument("candump line: identifier " + std::to_string(f.id) +
                                " too wide for a " + to_string(entry.kind) + " frame");
  }
  // "(" + 20 + "." + 6 + ") " + 15 + " " + 8 + "#" + 16 + "\n" fits easily.
  std::array<char, 96> buffer{};
  int n = std::snprintf(buffer.data(), buffer.size(), "(%010llu.%06u) %s ",
                        static_cast<unsigned long long>(entry.seconds), entry.micros,
                        entry.interface.c_str());
  const std::uint32_t id = entry.kind == LogFrameKind::kError ? f.id | kCanErrFlag : f.id;
  n += std::snprintf(buffer.data() + n, buffer.size() - static_cast<std::size_t>(n),
                     entry.kind == LogFrameKind::kStandard ? "%03X#" : "%08X#", id);
  for (std::size_t i = 0; i < f.dlc; ++i) {
    n += std::snprintf(buffer.data() + n, buffer.size() - static_cast<std::size_t>(n), "%02X",
                       f.data[i]);
  }
  return std::string(buffer.data(), static_cast<std::size_t>(n)) + '\n';
}

}  // namespace acas::offline
