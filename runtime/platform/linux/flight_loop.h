// The flight binary's loop, callable in-process: acas-fc runs it on a SocketCAN transport, host
// tests and benchmarks on one end of a UnixTransport pair (run it in a thread and drive the other
// end). It owns the 1 Hz cycle timer and the epoll set; the caller owns the transport, the core
// and all memory (the binary keeps them static).
//
// What it does, in every state (runtime/core/fc/README.md has the details):
// - loads the blob (and the public key) before the first cycle, and again every
//   blob_retry_cycles timer ticks while the core is not armed, so that a fixed file recovers it;
// - real-time mode: one cycle per timer tick; sync mode: one cycle per valid SYNC, and the STATUS
//   pages on each tick that saw no cycle (the heartbeat never stops);
// - a lost link (interface down or gone) is retried on every tick; the core hears of it
//   (DEGRADED, interface down), its counter checks start over when the link is back;
// - one line on log_fd for each change of mode, reason or link state and each new blob outcome.
//
// It returns on SIGINT / SIGTERM, on `stop`, after max_cycles, or when the peer of a Unix
// transport closed (so a test ends the loop by closing its end).
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <span>

#include "runtime/core/blob/blob_format.h"
#include "runtime/core/can/messages.h"
#include "runtime/core/fc/flight_core.h"
#include "runtime/core/mlp/kernel.h"
#include "runtime/platform/linux/cycle_timer.h"
#include "runtime/platform/linux/enum_list.h"
#include "runtime/platform/linux/frame_transport.h"

namespace acas::platform {

// The largest blob any network within config/capacities.h makes: header, input normalisation,
// every layer at the widest and in the widest precision (int16 weights), the most golden vectors,
// the largest manifest, trailer, each section padded to its alignment.
inline constexpr std::size_t kMaxBlobBytes =
    blob::kHeaderBytes + 4 * config::round_up(config::kMaxWidth * 4, blob::kSectionAlignment) +
    config::kMaxLayers *
        (config::round_up(config::kMaxWidth * config::kMaxWidth * config::kMaxElementBytes,
                          blob::kSectionAlignment) +
         3 * config::round_up(config::kMaxWidth * 4, blob::kSectionAlignment)) +
    2 * config::round_up(config::kMaxGoldenVectors * config::kMaxWidth * 4,
                         blob::kSectionAlignment) +
    config::round_up(config::kMaxManifestBytes, blob::kSectionAlignment) + blob::kTrailerBytes;
inline constexpr std::size_t kMaxKeyFileBytes = 256;
inline constexpr std::uint32_t kDefaultBlobRetryCycles = 5;
// Frames taken from the transport per wake-up, so that a flooded bus cannot starve the timer.
inline constexpr std::size_t kMaxFramesPerWake = 512;

// Exactly the identifiers the flight computer consumes (can::kFlightInputIds).
std::array<CanFilter, can::kFlightInputIds.size()> flight_filters();

struct FlightLoopOptions {
  fc::CoreConfig core;
  const char* blob_path = nullptr;    // re-read on every load attempt
  const char* pubkey_path = nullptr;  // the trusted key: 64 hex digits
  const mlp::KernelOps* kernel = nullptr;
  std::span<std::uint8_t> blob_buffer;  // 8-byte aligned; kMaxBlobBytes holds any valid blob
  std::span<std::byte> arena;           // the engine's, config::kArenaBytes
  std::uint64_t cycle_period_ns = kFlightCyclePeriodNs;
  std::uint32_t blob_retry_cycles = kDefaultBlobRetryCycles;  // ticks between load attempts
  std::uint32_t max_cycles = 0;             // return after this many cycles; 0: no limit
  const std::atomic<bool>* stop = nullptr;  // another thread's stop request, seen within 50 ms
  int log_fd = 2;                           // -1: no log
};

// LoopExit's enumerators and printable names, one list (enum_list.h).
#define ACAS_LOOP_EXITS(X)                                                     \
  /* SIGINT or SIGTERM */                                                      \
  X(kStopSignal, "stop signal")                                                \
  /* options.stop */                                                           \
  X(kStopRequested, "stop requested")                                          \
  /* options.max_cycles reached */                                             \
  X(kCycleLimit, "cycle limit")                                                \
  /* the other end of a socket pair is gone */                                 \
  X(kPeerClosed, "peer closed")                                                \
  /* a missing path, kernel or buffer, or a core configuration out of range */ \
  X(kBadOptions, "bad options")                                                \
  /* epoll or signalfd failed (logged with the system call) */                 \
  X(kEventLoopFailed, "event loop failed")                                     \
  /* the timerfd failed (logged with the system call) */                       \
  X(kTimerFailed, "timer failed")

enum class LoopExit : std::uint8_t { ACAS_LOOP_EXITS(ACAS_ENUMERATOR) };
const char* to_string(LoopExit exit);

// Runs until one of the exits above. `transport` may be open or not (a SocketCAN transport whose
// interface is not there yet is retried like a lost link).
LoopExit run_flight_loop(FrameTransport& transport, fc::FlightCore& core,
                         const FlightLoopOptions& options);

}  // namespace acas::platform
