// `acas stream`: plays an encounter set to a flight computer over SocketCAN (tools/stream) and
// shows its advisories as they come; writes the report, the advisory trace and the CAN record.
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "offline/common/atomic_file.h"
#include "offline/eval/trace.h"
#include "offline/sim/config_json.h"
#include "offline/sim/encounter_file.h"
#include "runtime/core/advisory/actions.h"
#include "tools/acas/cli_support.h"
#include "tools/acas/commands.h"
#include "tools/stream/socketcan_link.h"
#include "tools/stream/track_streamer.h"

namespace acas::cli {
namespace {

struct StreamArgs {
  std::string interface, encounters, mode = "sync", record_out, report_out, trace_out;
  bool closed_loop = false;
  bool quiet = false;
  unsigned timeout_ms = 2000;
  std::optional<std::uint32_t> stop_intruder_after;
};

std::string mode_cell(const std::optional<can::Mode>& mode, can::StatusReason reason) {
  if (!mode) {
    return "(no STATUS)";
  }
  std::string cell = can::to_string(*mode);
  if (reason != can::StatusReason::kNone) {
    cell += std::string(" (") + can::to_string(reason) + ")";
  }
  return cell;
}

// The live table: one row per cycle.
class AdvisoryTable {
 public:
  void header() const {
    std::cout << std::right << std::setw(5) << "enc" << std::setw(10) << "id" << std::setw(5) << "t"
              << std::setw(12) << "range ft" << std::setw(10) << "vert ft"
              << "  " << std::left << std::setw(16) << "advisory" << std::setw(7) << "alert"
              << "flight computer\n";
  }
  void row(const offline::CycleView& v) const {
    const std::string advisory = v.advisory ? advisory::action_name(v.advisory->action) : "(none)";
    const std::string alert = v.advisory ? (v.advisory->alert ? "ALERT" : "-") : "";
    std::cout << std::right << std::setw(5) << v.encounter_index << std::setw(10) << v.encounter_id
              << std::setw(5) << v.t << std::fixed << std::setprecision(0) << std::setw(12)
              << v.range_ft << std::setw(10) << v.vertical_ft << "  " << std::left << std::setw(16)
              << advisory << std::setw(7) << alert << mode_cell(v.mode, v.reason) << std::endl;
  }
};

std::string summary_line(const offline::MissingAdvisory& m) {
  return "encounter " + std::to_string(m.encounter_id) + " at t = " + std::to_string(m.t) +
         " s: " + m.why + "; flight computer " + mode_cell(m.mode, m.reason);
}

void print_summary(const StreamArgs& a, const offline::StreamReport& report,
                   const offline::Metrics& metrics) {
  std::cout << std::defaultfloat << std::setprecision(4) << "\n"
            << a.encounters << " over " << a.interface << " (" << to_string(report.mode) << ", "
            << (report.closed_loop ? "closed" : "open") << " loop): " << report.completed_count()
            << " of " << report.completed.size() << " encounters completed, " << report.cycles
            << " cycles, " << report.frames_sent << " frames sent\n";
  if (report.stop_intruder_after) {
    std::cout << "fault drill: the intruder's track stopped after " << *report.stop_intruder_after
              << " cycles of each encounter (metrics are not the evaluator's)\n";
  }
  const char* names[] = {"P(NMAC)", "P(Alert)", "P(Reversal)"};
  for (std::size_t k = 0; k < 3; ++k) {
    const offline::Proportion& p = metrics.p[k];
    std::cout << std::left << std::setw(12) << names[k] << p.value << " [" << p.lo << ", " << p.hi
              << "]\n";
  }
  if (report.last_status) {
    const can::StatusReport& s = *report.last_status;
    char blob_id[9];
    std::snprintf(blob_id, sizeof blob_id, "%08x", s.blob_id);
    std::cout << "flight computer: " << mode_cell(s.mode, s.reason) << ", blob " << blob_id
              << ", kernel " << mlp::to_string(s.kernel) << ", cycle time last " << s.last_cycle_us
              << " us, max " << s.max_cycle_us << " us\n";
  }
  std::size_t rejected = 0;
  for (const std::uint64_t n : report.received.rejected) {
    rejected += n;
  }
  if (rejected + report.received.unexpected_advisories + report.received.error_frames > 0) {
    std::cout << "received and refused: " << rejected << " frames (CRC, counter, range...), "
              << report.received.unexpected_advisories << " unexpected advisories, "
              << report.received.error_frames << " error frames\n";
  }
}

void write_outputs(const StreamArgs& a, const offline::EncounterSet& set,
                   const offline::StreamReport& report) {
  if (!a.report_out.empty()) {
    nlohmann::json j = offline::to_json(set.encounters, report);
    j["encounters_file"] = a.encounters;
    j["interface"] = a.interface;
    j["created_utc"] = utc_now();
    offline::write_file_atomically(a.report_out, j.dump(2) + "\n");
    std::cout << "wrote " << a.report_out << "\n";
  }
  if (!a.trace_out.empty()) {
    offline::write_file_atomically(a.trace_out, offline::trace_csv(set.encounters, report.traces));
    std::cout << "wrote " << a.trace_out << "\n";
  }
  if (!a.record_out.empty()) {
    offline::write_file_atomically(a.record_out, report.record);
    std::cout << "wrote " << a.record_out << "\n";
  }
}

void run_stream(const StreamArgs& a) {
  const offline::EncounterSet set = offline::load_encounter_set(a.encounters);
  offline::StreamOptions options;
  options.dynamics = offline::generation_dynamics(set);
  options.closed_loop = a.closed_loop;
  options.mode = offline::stream_mode_from_string(a.mode);
  options.timeout = std::chrono::milliseconds(a.timeout_ms);
  options.record = !a.record_out.empty();
  options.record_interface = a.interface;
  options.stop_intruder_after = a.stop_intruder_after;
  platform::SocketCanTransport transport;
  const auto filters = offline::stream_filters();
  offline::open_socketcan(transport, a.interface, filters);
  const AdvisoryTable table;
  if (!a.quiet) {
    table.header();
    options.on_cycle = [&table](const offline::CycleView& v) { table.row(v); };
  }
  const offline::StreamReport report =
      offline::stream_encounters(transport, set.encounters, options);
  transport.close();

  print_summary(a, report, offline::completed_metrics(set.encounters, report));
  write_outputs(a, set, report);
  if (report.stopped) {
    throw std::runtime_error("stopped by a signal after " + std::to_string(report.cycles) +
                             " cycles; the files above hold what was streamed");
  }
  if (!report.missing.empty()) {
    throw std::runtime_error(
        std::to_string(report.missing.size()) + " cycle(s) without an advisory" +
        (report.gave_up ? " (gave up after " + std::to_string(options.max_abandoned_in_a_row) +
                              " encounters in a row)"
                        : std::string()) +
        "; first: " + summary_line(report.missing.front()) +
        (a.report_out.empty() ? std::string() : "; " + a.report_out + " lists them all"));
  }
}

}  // namespace

void add_stream_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "stream", "Play an encounter set to a flight computer over CAN and read back its advisories");
  auto a = std::make_shared<StreamArgs>();
  cmd->add_option("--can", a->interface, "CAN interface (e.g. vcan0)")->required();
  cmd->add_option("--encounters", a->encounters, "Encounter set file")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_flag("--closed-loop", a->closed_loop,
                "Fly each advisory on the simulated ownship (default: open loop, the ownship "
                "keeps to its own commands)");
  cmd->add_option("--mode", a->mode,
                  "sync: SYNC each cycle and wait for its ADVISORY (acas-fc --mode sync); "
                  "realtime: one cycle a second")
      ->check(CLI::IsMember({"sync", "realtime"}));
  cmd->add_option("--timeout-ms", a->timeout_ms, "Sync: the longest wait for a cycle's ADVISORY")
      ->check(CLI::Range(1U, 60000U));
  cmd->add_option(
      "--record", a->record_out,
      "Write every frame sent and received as a candump -L log (canplayer, python-can)");
  cmd->add_option("--report", a->report_out,
                  "Write outcomes, metrics, missing advisories and counters as JSON");
  cmd->add_option("--trace", a->trace_out,
                  "Write every cycle's advisory as CSV, the format of `acas eval --trace`");
  cmd->add_option("--stop-intruder-after", a->stop_intruder_after,
                  "Fault drill: send the intruder's track only in the first N cycles of each "
                  "encounter, then the ownship state alone (the flight computer drops the track: "
                  "DEGRADED); advisories and metrics then differ from `acas eval`")
      ->check(CLI::Range(0U, 86400U));
  cmd->add_flag("--quiet", a->quiet, "No live table");
  cmd->callback([a] { run_stream(*a); });
}

}  // namespace acas::cli
