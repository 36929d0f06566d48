// acas-fc: the flight binary. Reads its arguments, opens the CAN interface and runs the flight
// loop (flight_loop.h) until SIGINT or SIGTERM. Every failure after the arguments keeps the unit
// running with its 1 Hz heartbeat and the reason in STATUS: a missing or bad blob (FAULT,
// retried), an interface that is down or not there yet (retried every cycle).
//
//   acas-fc --can IFACE --blob FILE --pubkey FILE [--mode realtime|sync] [--kernel NAME]
//
// Exit status: 0 after a stop signal, 2 for bad arguments, 1 when the loop itself cannot run.
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "runtime/core/fc/flight_core.h"
#include "runtime/core/mlp/dispatch.h"
#include "runtime/platform/linux/flight_loop.h"
#include "runtime/platform/linux/socketcan_transport.h"

namespace {

using acas::platform::LoopExit;

constexpr const char* kUsage =
    "usage: acas-fc --can IFACE --blob FILE --pubkey FILE [--mode realtime|sync] "
    "[--kernel NAME]\n"
    "  --can IFACE     the CAN interface (e.g. can0, vcan0)\n"
    "  --blob FILE     the signed weight blob (acas export)\n"
    "  --pubkey FILE   the trusted public key, 64 hex digits (acas keygen)\n"
    "  --mode MODE     realtime: a cycle per second (default); sync: a cycle per SYNC frame\n"
    "  --kernel NAME   reference, avx2, avx512vnni, neon or neon-dot (default: ACAS_KERNEL, or\n"
    "                  the fastest this CPU runs)\n";

struct Arguments {
  const char* interface = nullptr;
  const char* blob = nullptr;
  const char* pubkey = nullptr;
  const char* mode = "realtime";
  const char* kernel = nullptr;
};

// One line naming what is wrong and what to do; exit status 2.
int usage_error(const char* what, const char* value) {
  (void)std::fprintf(stderr, "acas-fc: %s%s%s; see acas-fc --help\n", what,
                     value == nullptr ? "" : ": ", value == nullptr ? "" : value);
  return 2;
}

// The value of `--flag VALUE` at argv[i], or null when it is missing.
const char* value_of(int argc, char** argv, int& i) {
  if (i + 1 >= argc) {
    return nullptr;
  }
  ++i;
  return argv[i];
}

// 0: parsed; 1: --help shown; 2: an error was reported.
int parse(int argc, char** argv, Arguments& args) {
  struct Flag {
    const char* name;
    const char** value;
  };
  const std::array<Flag, 5> flags = {{{"--can", &args.interface},
                                      {"--blob", &args.blob},
                                      {"--pubkey", &args.pubkey},
                                      {"--mode", &args.mode},
                                      {"--kernel", &args.kernel}}};
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0) {
      (void)std::fputs(kUsage, stdout);
      return 1;
    }
    const Flag* flag = nullptr;
    for (const Flag& f : flags) {
      flag = std::strcmp(argv[i], f.name) == 0 ? &f : flag;
    }
    if (flag == nullptr) {
      return usage_error("unknown argument", argv[i]);
    }
    const char* value = value_of(argc, argv, i);
    if (value == nullptr) {
      return usage_error("missing value after", flag->name);
    }
    *flag->value = value;
  }
  if (args.interface == nullptr || args.blob == nullptr || args.pubkey == nullptr) {
    return usage_error("--can, --blob and --pubkey are required", nullptr);
  }
  return 0;
}

// Static storage: the flight binary allocates nothing after start-up, and these are large.
alignas(64) std::array<std::uint8_t, acas::platform::kMaxBlobBytes> g_blob;
alignas(64) std::array<std::byte, acas::config::kArenaBytes> g_arena;
acas::fc::FlightCore g_core;
acas::platform::SocketCanTransport g_transport;

}  // namespace

int main(int argc, char** argv) {
  Arguments args;
  const int parsed = parse(argc, argv, args);
  if (parsed != 0) {
    return parsed == 1 ? 0 : parsed;
  }
  acas::platform::FlightLoopOptions options;
  if (!acas::fc::parse_timing_mode(args.mode, &options.core.timing)) {
    return usage_error("--mode must be realtime or sync, not", args.mode);
  }
  const acas::mlp::KernelRequest kernel = acas::mlp::kernel_request(args.kernel);
  const acas::mlp::DispatchStatus dispatch =
      acas::mlp::select_kernel(kernel.name, acas::mlp::detect_cpu_features(), &options.kernel);
  if (dispatch != acas::mlp::DispatchStatus::kOk) {
    (void)std::fprintf(stderr, "acas-fc: kernel %s (%s): %s; see acas-fc --help\n", kernel.name,
                       kernel.source, acas::mlp::to_string(dispatch));
    return 2;
  }
  const auto filters = acas::platform::flight_filters();
  const acas::platform::TransportStatus opened = g_transport.open(args.interface, filters);
  if (opened == acas::platform::TransportStatus::kBadArgument) {
    return usage_error("not a usable interface name", args.interface);
  }
  options.blob_path = args.blob;
  options.pubkey_path = args.pubkey;
  options.blob_buffer = g_blob;
  options.arena = g_arena;
  options.log_fd = STDERR_FILENO;
  const LoopExit exit = acas::platform::run_flight_loop(g_transport, g_core, options);
  g_transport.close();
  if (exit == LoopExit::kStopSignal) {
    return 0;
  }
  (void)std::fprintf(stderr, "acas-fc: the flight loop ended: %s\n",
                     acas::platform::to_string(exit));
  return 1;
}
