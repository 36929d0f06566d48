// The can-utils log format, as `candump -L` prints it and `candump -l` logs it, and as
// `canplayer`, `log2long`, `log2asc` and python-can's CanutilsLogReader read it: one frame a line,
//
//   (1700000000.123456) vcan0 0AC50030#1F20000000000000
//
// the receive time in seconds and exactly six digits of microseconds, the interface, and the frame
// as can-utils' lib.c prints it: the identifier in upper-case hex, 3 digits for an 11-bit one, 8
// for a 29-bit one or an error frame (whose identifier then carries CAN_ERR_FLAG, 0x20000000,
// and the error classes), '#', then the data bytes in hex.
//
// Reading takes everything those programs write. Lines that do not start with '(' are comments
// (canplayer's rule: candump's "DROPCOUNT" notes, blank lines). Remote frames ("#R"), CAN FD
// frames ("##") and CAN XL frames are checked and then skipped and counted, never returned: no
// message of schemas/acas.dbc is one. A padded interface column (candump on several interfaces),
// the optional '.' between data bytes, a raw DLC 9..F after 8 data bytes ("_F") and candump -x's
// or python-can's trailing " T" / " R" are accepted. Anything else is refused with the source,
// the line number and the line.
//
// Writing produces exactly candump -L's line (timestamp zero-padded to 10 digits, no direction
// suffix), so that our recordings replay with canplayer and load in python-can.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "runtime/core/can/frame.h"

namespace acas::offline {

inline constexpr std::uint32_t kCanErrFlag = 0x2000'0000U;  // linux/can.h CAN_ERR_FLAG
inline constexpr std::uint32_t kMaxStandardId = 0x7FFU;
inline constexpr std::size_t kMaxInterfaceNameChars = 15;  // IFNAMSIZ without its terminating zero

enum class LogFrameKind : std::uint8_t {
  kExtended,  // 29-bit data frame: every message of schemas/acas.dbc
  kStandard,  // 11-bit data frame
  kError,     // controller error frame: frame.id holds the error classes (without CAN_ERR_FLAG)
};
const char* to_string(LogFrameKind kind);

struct LogEntry {
  std::uint64_t seconds = 0;
  std::uint32_t micros = 0;  // 0 .. 999999
  std::string interface;
  LogFrameKind kind = LogFrameKind::kExtended;
  can::Frame frame;
};

struct CandumpLog {
  std::vector<LogEntry> entries;  // in file order
  // Lines read and not returned, by kind.
  std::size_t comments = 0;
  std::size_t remote = 0;
  std::size_t fd = 0;
  std::size_t xl = 0;
};

// `source` names the text in errors. Throws std::runtime_error "SOURCE:LINE: what, in 'line'".
CandumpLog parse_candump_log(std::string_view text, const std::string& source);
CandumpLog read_candump_log(const std::filesystem::path& path);

// One line, newline included. Throws std::invalid_argument for what the format cannot hold (an
// identifier too wide for its kind, more than 8 bytes, micros over 999999, an interface name that
// is empty, too long or holds white space).
std::string format_candump_line(const LogEntry& entry);

}  // namespace acas::offline
