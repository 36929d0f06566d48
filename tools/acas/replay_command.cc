// `acas replay`: plays a candump -L log (ours from `acas stream --record`, or candump's) onto a
// CAN interface, as canplayer would.
#include <iomanip>
#include <iostream>
#include <stdexcept>

#include "tools/acas/commands.h"
#include "tools/stream/candump_log.h"
#include "tools/stream/log_replay.h"
#include "tools/stream/socketcan_link.h"

namespace acas::cli {
namespace {

struct ReplayArgs {
  std::string log, interface;
  bool fast = false;
};

void run_replay(const ReplayArgs& a) {
  const offline::CandumpLog log = offline::read_candump_log(a.log);
  if (log.entries.empty()) {
    throw std::runtime_error(a.log + ": no data frame to replay (" + std::to_string(log.comments) +
                             " comment lines, " + std::to_string(log.remote + log.fd + log.xl) +
                             " remote or FD frames); is it a candump -L log?");
  }
  platform::SocketCanTransport transport;
  offline::open_socketcan(transport, a.interface, {});  // sends only: no receive filters
  offline::ReplayOptions options;
  options.fast = a.fast;
  const offline::ReplayReport report = offline::replay_log(transport, log, options);
  transport.close();
  std::cout << std::setprecision(3) << "replayed " << report.sent << " frames of " << a.log
            << " onto " << a.interface << " in " << report.seconds << " s";
  const std::size_t skipped =
      report.skipped_standard + report.skipped_error + log.remote + log.fd + log.xl;
  if (skipped > 0) {
    std::cout << "; skipped " << report.skipped_standard << " 11-bit, " << report.skipped_error
              << " error, " << log.remote << " remote, " << log.fd << " CAN FD and " << log.xl
              << " CAN XL frames";
  }
  std::cout << "\n";
}

}  // namespace

void add_replay_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "replay", "Play a candump -L log (e.g. acas stream --record) onto a CAN interface");
  auto a = std::make_shared<ReplayArgs>();
  cmd->add_option("log", a->log, "The log file")->required()->check(CLI::ExistingFile);
  cmd->add_option("--can", a->interface, "CAN interface (e.g. vcan0)")->required();
  cmd->add_flag("--fast", a->fast, "Ignore the timestamps: send as fast as the interface takes");
  cmd->callback([a] { run_replay(*a); });
}

}  // namespace acas::cli
