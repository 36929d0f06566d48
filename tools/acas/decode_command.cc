// `acas decode`: a candump -L log (candump's, or `acas stream --record`) decoded frame by frame
// with the flight code's own codec (runtime/core/can), as a receiver of schemas/acas.dbc sees the
// bus: each message by name with its signals and units, and every frame a receiver would refuse
// (CRC, length, range, reserved bits, rolling counter) marked "rejected:" with the reason.
//
// Text: the log line, then the message and its signals, e.g.
//   (1700000000.123456) vcan0 0AC50030#...  OWNSHIP_STATE Counter=3 NavValid=1 VelNorth=150.0625
//   ft/s ...
// Names are the DBC's, numbers bare with their unit after them, text in double quotes. --json
// writes one JSON object a frame (JSON Lines) with the same content.
#include <cstdio>
#include <iostream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include "runtime/core/can/codec.h"
#include "runtime/core/can/counter_check.h"
#include "tools/acas/commands.h"
#include "tools/stream/candump_log.h"
#include "tools/stream/track_streamer.h"

namespace acas::cli {
namespace {

struct DecodeArgs {
  std::string log;
  bool json = false;
};

// The DBC's signal names of the STATUS frame counters, indexed by can::FrameCounter.
constexpr std::array<const char*, can::kFrameCounterCount> kCounterSignals = {
    "RejectedCrc",      "RejectedCounter",   "RejectedRange",  "RejectedLength",
    "RejectedReserved", "RejectedUnknownId", "RejectedFormat", "RejectedStale",
    "RejectedCapacity", "BusErrors",         "TxFailures",     "RxOverruns"};

struct Signal {
  std::string name;
  nlohmann::json value;  // a number, or text
  std::string unit;
};

// One log line as a receiver sees it.
struct DecodedFrame {
  std::string message;   // the DBC name; "unknown", "11-bit frame", "error frame"
  std::string rejected;  // why a receiver refuses it; empty: accepted
  std::vector<Signal> signals;
};

class Signals {
 public:
  explicit Signals(std::vector<Signal>& out) : out_(out) {}
  // Integers stay integers (a 32-bit cycle prints whole); floats are the bus's physical values.
  template <typename T>
  Signals& num(const char* name, T value, const char* unit = "") {
    if constexpr (std::is_floating_point_v<T>) {
      out_.push_back({name, static_cast<double>(value), unit});
    } else {
      out_.push_back({name, static_cast<std::int64_t>(value), unit});
    }
    return *this;
  }
  Signals& text(const char* name, const std::string& value) {
    out_.push_back({name, value, ""});
    return *this;
  }

 private:
  std::vector<Signal>& out_;
};

void add_signals(const can::OwnshipStateMsg& m, Signals s) {
  s.num("NavValid", m.nav_valid)
      .num("VelNorth", m.vel_north, "ft/s")
      .num("VelEast", m.vel_east, "ft/s")
      .num("VelUp", m.vel_up, "ft/s");
}
void add_signals(const can::IntruderHposMsg& m, Signals s) {
  s.num("Sequence", m.sequence)
      .num("TrackId", m.track_id)
      .num("RelNorth", m.rel_north, "ft")
      .num("RelEast", m.rel_east, "ft");
}
void add_signals(const can::IntruderHvelMsg& m, Signals s) {
  s.num("Sequence", m.sequence)
      .num("TrackId", m.track_id)
      .num("VelNorth", m.vel_north, "ft/s")
      .num("VelEast", m.vel_east, "ft/s");
}
void add_signals(const can::IntruderVertMsg& m, Signals s) {
  s.num("Sequence", m.sequence)
      .num("TrackId", m.track_id)
      .num("RelUp", m.rel_up, "ft")
      .num("VelUp", m.vel_up, "ft/s");
}
void add_signals(const can::SyncMsg& m, Signals s) {
  s.num("Reset", m.reset).num("Cycle", m.cycle, "cycle");
}
void add_signals(const can::AdvisoryMsg& m, Signals s) {
  s.num("Cycle", m.cycle, "cycle")
      .num("Action", m.action)
      .text("ActionName", advisory::action_name(m.action))
      .num("VerticalSense", m.vertical_sense)
      .num("HorizontalSense", m.horizontal_sense)
      .num("Alert", m.alert)
      .num("Strength", m.strength)
      .num("ThreatId", m.threat_id);
}
void add_signals(const can::QValueMsg& m, Signals s) {
  s.num("Action", m.action)
      .text("ActionName", advisory::action_name(m.action))
      .num("CycleLow", m.cycle_low, "cycle")
      .num("Q", m.q);
}
// Only the fields of the page received (a page carries some of the report).
void add_signals(const can::StatusMsg& m, Signals s) {
  const can::StatusReport& r = m.report;
  s.num("Page", m.page);
  switch (m.page) {
    case 0:
      s.text("Mode", can::to_string(r.mode))
          .text("Reason", can::to_string(r.reason))
          .num("Cycle", r.cycle, "cycle")
          .num("ActiveTracks", r.active_tracks);
      break;
    case 1:
      s.num("LastCycleTime", r.last_cycle_us, "us").num("MaxCycleTime", r.max_cycle_us, "us");
      break;
    case 2: {
      char blob_id[9];
      std::snprintf(blob_id, sizeof blob_id, "%08x", r.blob_id);
      s.text("BlobId", blob_id)
          .text("BlobStatus", blob::to_string(r.blob_status))
          .text("KernelId", mlp::to_string(r.kernel));
      break;
    }
    case 3:
      s.num("CycleSlips", r.cycle_slips).num("TracksDropped", r.tracks_dropped);
      break;
    default:
      for (std::size_t k = 3U * (m.page - 4U); k < 3U * (m.page - 3U); ++k) {
        s.num(kCounterSignals[k], r.frames[k], "frames");
      }
  }
}

// Rolling counters per (interface, identifier), restarted after kSourceSilence as a receiver does.
class CounterChecks {
 public:
  can::CounterStatus check(const offline::LogEntry& e, std::uint8_t counter) {
    const std::uint64_t now_us = e.seconds * 1000000U + e.micros;
    Source& source = sources_[{e.interface, e.frame.id}];
    const auto silence_us = static_cast<std::uint64_t>(
        std::chrono::duration_cast<std::chrono::microseconds>(offline::kSourceSilence).count());
    if (source.check.primed() && now_us - source.last_us > silence_us) {
      source.check.reset();
    }
    source.last_us = now_us;
    return source.check.check(counter);
  }

 private:
  struct Source {
    can::CounterCheck check;
    std::uint64_t last_us = 0;
  };
  std::map<std::pair<std::string, std::uint32_t>, Source> sources_;
};

template <typename Msg>
void decode_as(const offline::LogEntry& e, CounterChecks& counters, DecodedFrame& out) {
  Msg msg;
  const can::CodecStatus status = can::decode(e.frame, msg);
  if (status != can::CodecStatus::kOk) {
    out.rejected = can::to_string(status);
    return;
  }
  Signals(out.signals).num("Counter", msg.counter);
  add_signals(msg, Signals(out.signals));
  const can::CounterStatus counter = counters.check(e, msg.counter);
  if (counter != can::CounterStatus::kOk) {
    out.rejected = can::to_string(counter);
  }
}

DecodedFrame decode_entry(const offline::LogEntry& e, CounterChecks& counters) {
  DecodedFrame out;
  if (e.kind == offline::LogFrameKind::kStandard) {
    out.message = "11-bit frame";
    out.rejected = "standard identifier (the contract has 29-bit ones only)";
    return out;
  }
  if (e.kind == offline::LogFrameKind::kError) {
    out.message = "error frame";
    char classes[11];
    std::snprintf(classes, sizeof classes, "0x%08x", e.frame.id);
    out.signals.push_back({"Classes", classes, ""});
    return out;
  }
  const can::MessageKind kind = can::classify(e.frame.id);
  out.message = can::to_string(kind);
  switch (kind) {
    case can::MessageKind::kAdvisory:
      decode_as<can::AdvisoryMsg>(e, counters, out);
      break;
    case can::MessageKind::kSync:
      decode_as<can::SyncMsg>(e, counters, out);
      break;
    case can::MessageKind::kOwnshipState:
      decode_as<can::OwnshipStateMsg>(e, counters, out);
      break;
    case can::MessageKind::kIntruderHpos:
      decode_as<can::IntruderHposMsg>(e, counters, out);
      break;
    case can::MessageKind::kIntruderHvel:
      decode_as<can::IntruderHvelMsg>(e, counters, out);
      break;
    case can::MessageKind::kIntruderVert:
      decode_as<can::IntruderVertMsg>(e, counters, out);
      break;
    case can::MessageKind::kStatus:
      decode_as<can::StatusMsg>(e, counters, out);
      break;
    case can::MessageKind::kQValues:
      decode_as<can::QValueMsg>(e, counters, out);
      break;
    case can::MessageKind::kUnknown:
      out.rejected = "unknown identifier";
      break;
  }
  return out;
}

std::string time_text(const offline::LogEntry& e) {
  char text[32];
  std::snprintf(text, sizeof text, "%llu.%06u", static_cast<unsigned long long>(e.seconds),
                e.micros);
  return text;
}

// The log line as candump -L writes it, without its newline.
std::string raw_line(const offline::LogEntry& e) {
  std::string line = offline::format_candump_line(e);
  line.pop_back();
  return line;
}

std::string text_line(const offline::LogEntry& e, const DecodedFrame& d) {
  std::ostringstream out;
  out.precision(9);  // every value the bus carries prints exactly enough to read back as float
  out << raw_line(e) << "  " << d.message;
  if (!d.rejected.empty()) {
    out << " rejected: " << d.rejected;
  }
  for (const Signal& s : d.signals) {
    out << " " << s.name << "=";
    if (s.value.is_string()) {
      out << '"' << s.value.get<std::string>() << '"';
    } else if (s.value.is_number_integer()) {
      out << s.value.get<std::int64_t>();
    } else {
      out << s.value.get<double>();
    }
    if (!s.unit.empty()) {
      out << " " << s.unit;
    }
  }
  return out.str();
}

nlohmann::json json_line(const offline::LogEntry& e, const DecodedFrame& d) {
  nlohmann::json signals = nlohmann::json::object();
  nlohmann::json units = nlohmann::json::object();
  for (const Signal& s : d.signals) {
    signals[s.name] = s.value;
    if (!s.unit.empty()) {
      units[s.name] = s.unit;
    }
  }
  const std::string line = raw_line(e);
  nlohmann::json j = {{"time", time_text(e)},
                      {"interface", e.interface},
                      {"frame", line.substr(line.rfind(' ') + 1)},
                      {"message", d.message},
                      {"signals", signals},
                      {"units", units}};
  if (!d.rejected.empty()) {
    j["rejected"] = d.rejected;
  }
  return j;
}

void run_decode(const DecodeArgs& a) {
  const offline::CandumpLog log = offline::read_candump_log(a.log);
  CounterChecks counters;
  std::size_t rejected = 0;
  for (const offline::LogEntry& e : log.entries) {
    const DecodedFrame d = decode_entry(e, counters);
    rejected += d.rejected.empty() ? 0 : 1;
    if (a.json) {
      std::cout << json_line(e, d).dump() << "\n";
    } else {
      std::cout << text_line(e, d) << "\n";
    }
  }
  // The tally goes to stderr, so that stdout holds only frames (for grep, awk, jq).
  std::cerr << a.log << ": " << log.entries.size() << " frames, " << rejected << " rejected; "
            << log.comments << " comment lines, " << log.remote + log.fd + log.xl
            << " remote, CAN FD or CAN XL frames skipped\n";
}

}  // namespace

void add_decode_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "decode",
      "Decode a candump -L log with the flight code's CAN codec: messages, signals, rejections");
  auto a = std::make_shared<DecodeArgs>();
  cmd->add_option("log", a->log, "The log (candump -L, acas stream --record)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_flag("--json", a->json, "One JSON object a frame (JSON Lines) instead of text");
  cmd->callback([a] { run_decode(*a); });
}

}  // namespace acas::cli
