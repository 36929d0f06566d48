// libFuzzer target: the candump -L log reader (acas stream --replay) on arbitrary text, and each
// entry it returns written back and read again to the same frame. std::runtime_error
// "SOURCE:LINE: ..." is its documented refusal; anything else is a bug.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>

#include "tools/stream/candump_log.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  acas::offline::CandumpLog log;
  try {
    log = acas::offline::parse_candump_log(text, "fuzz.log");
  } catch (const std::runtime_error&) {
    return 0;  // a refused log: expected
  }
  for (const acas::offline::LogEntry& entry : log.entries) {
    std::string line;
    try {
      line = acas::offline::format_candump_line(entry);
    } catch (const std::invalid_argument&) {
      continue;  // what the format cannot hold (documented)
    }
    const acas::offline::CandumpLog again = acas::offline::parse_candump_log(line, "again.log");
    const acas::can::Frame& a = again.entries.size() == 1 ? again.entries[0].frame : entry.frame;
    if (again.entries.size() != 1 || a.id != entry.frame.id || a.dlc != entry.frame.dlc ||
        std::memcmp(a.data.data(), entry.frame.data.data(), std::min<std::size_t>(a.dlc, 8)) != 0) {
      __builtin_trap();  // a line we wrote does not read back as the frame it holds
    }
  }
  return 0;
}
