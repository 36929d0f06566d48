// Flight cycle time on the host: the real flight loop (run_flight_loop) in its own thread on one
// end of a Unix socket pair, this program on the other as the simulator in sync mode. Every cycle
// it sends the ownship state, `intruders` track updates (three frames each) and SYNC, and reads
// the answer; the compute time of each cycle is what the flight computer itself reports in its
// STATUS page 1 (LastCycleTime: from the SYNC taken off the socket to the advisory frames ready:
// observations, one batched inference, the multi-threat rule). The network is the paper's
// 25 -> 7 x 512 -> 9, random weights of either precision (the kernels' time does not depend on
// the values), flown with or without a look-ahead (two rows per intruder, runtime/core/lookahead).
//
//   fc_cycle_bench [--cycles=10000] [--intruders=32] [--kernel=NAME] [--precision=int8|int16]
//                  [--lookahead=S]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "offline/export/blob_writer.h"
#include "runtime/core/can/codec.h"
#include "runtime/core/lookahead/lookahead.h"
#include "runtime/core/mlp/dispatch.h"
#include "tools/harness/input_sender.h"
#include "tools/harness/loop_driver.h"
#include "tools/harness/loop_setup.h"
#include "tools/harness/random_network.h"

namespace {

using namespace acas;

struct Options {
  std::uint32_t cycles = 10000;
  std::uint32_t intruders = config::kMaxIntruders;
  const char* kernel = nullptr;
  bool int16 = false;
  std::uint32_t lookahead_s = 0;  // the blob's look-ahead: two rows per intruder when on
};

bool parse(int argc, char** argv, Options& o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind("--cycles=", 0) == 0) {
      o.cycles = static_cast<std::uint32_t>(std::stoul(a.substr(9)));
    } else if (a.rfind("--intruders=", 0) == 0) {
      o.intruders = static_cast<std::uint32_t>(std::stoul(a.substr(12)));
    } else if (a == "--precision=int8" || a == "--precision=int16") {
      o.int16 = a == "--precision=int16";
    } else if (a.rfind("--lookahead=", 0) == 0) {
      o.lookahead_s = static_cast<std::uint32_t>(std::stoul(a.substr(12)));
    } else if (a.rfind("--kernel=", 0) == 0) {
      o.kernel = argv[i] + 9;
    } else {
      std::fprintf(stderr, "fc_cycle_bench: unknown argument %s\n", argv[i]);
      return false;
    }
  }
  if (o.cycles == 0 || o.intruders == 0 || o.intruders > config::kMaxIntruders ||
      o.lookahead_s > lookahead::kMaxHorizonS) {
    std::fprintf(stderr,
                 "fc_cycle_bench: --cycles >= 1, --intruders in 1..%zu, --lookahead in 0..%u\n",
                 config::kMaxIntruders, static_cast<unsigned>(lookahead::kMaxHorizonS));
    return false;
  }
  return true;
}

// Intruders spread around the ownship, each closing on its own line.
obs::IntruderTrack intruder(std::uint32_t index, std::uint32_t cycle) {
  const float spread = static_cast<float>(index);
  const float t = static_cast<float>(cycle % 60);
  return {6000.0F - 1500.0F * (spread / 8.0F) - 90.0F * t,
          -4000.0F + 250.0F * spread,
          -600.0F + 40.0F * spread,
          -150.0F + 5.0F * spread,
          40.0F - 2.5F * spread,
          (index % 2 == 0 ? 1.0F : -1.0F) * 4.0F};
}

std::uint32_t percentile(const std::vector<std::uint32_t>& sorted, double p) {
  const auto rank = static_cast<std::size_t>(p / 100.0 * static_cast<double>(sorted.size()));
  return sorted[std::min(rank, sorted.size() - 1)];
}

void report(const char* what, std::vector<std::uint32_t> us) {
  std::sort(us.begin(), us.end());
  double sum = 0;
  for (const std::uint32_t v : us) {
    sum += v;
  }
  std::printf("%-52s p50 %7u  p99 %7u  max %7u  mean %9.1f\n", what, percentile(us, 50),
              percentile(us, 99), us.back(), sum / static_cast<double>(us.size()));
}

int run(const Options& o) {
  const mlp::KernelOps* kernel = nullptr;
  const mlp::KernelRequest request = mlp::kernel_request(o.kernel);
  const mlp::DispatchStatus dispatch =
      mlp::select_kernel(request.name, mlp::detect_cpu_features(), &kernel);
  if (dispatch != mlp::DispatchStatus::kOk) {
    std::fprintf(stderr, "fc_cycle_bench: kernel %s (%s): %s\n", request.name, request.source,
                 mlp::to_string(dispatch));
    return 2;
  }
  std::vector<std::uint16_t> dims = {obs::kFeatureCount};
  dims.insert(dims.end(), 7, 512);
  dims.push_back(advisory::kActionCount);
  offline::QuantizedModel model =
      o.int16 ? harness::random_network16(dims, 42) : harness::random_network(dims, 42);
  model.observation_version = obs::kObservationVersion;
  const offline::SigningKey key = offline::generate_signing_key();
  offline::BlobContents contents;
  contents.model = &model;
  contents.golden_inputs.assign(2 * obs::kFeatureCount, 0.25F);
  contents.manifest_json = R"({"bench":"fc_cycle_bench"})";
  contents.lookahead_s = static_cast<std::uint8_t>(o.lookahead_s);
  const std::vector<std::uint8_t> blob = offline::write_blob(contents, key);

  const harness::BlobFiles files(key);
  files.write_blob(blob);
  harness::LoopStorage storage(files, *kernel);
  storage.options.log_fd = -1;
  harness::LoopDriver driver;
  if (!driver.start(*storage.core, storage.options)) {
    std::fprintf(stderr, "fc_cycle_bench: cannot make the socket pair\n");
    return 1;
  }

  harness::InputSender sender;
  std::array<can::Frame, harness::kMaxAnswerFrames> answer{};
  std::vector<std::uint32_t> compute_us;
  std::vector<std::uint32_t> round_trip_us;
  compute_us.reserve(o.cycles);
  round_trip_us.reserve(o.cycles);
  can::StatusReport status;
  std::uint32_t advised = 0;
  std::uint32_t heartbeats = 0;  // queued while this process was descheduled past a period
  for (std::uint32_t k = 1; k <= o.cycles; ++k) {
    bool ok = driver.send(sender.ownship({220.0F, 15.0F, 1.5F}));
    for (std::uint32_t i = 0; i < o.intruders; ++i) {
      for (const can::Frame& f : sender.track(static_cast<std::uint8_t>(i),
                                              static_cast<std::uint8_t>(k % 16), intruder(i, k))) {
        ok = ok && driver.send(f);
      }
    }
    const auto sent = std::chrono::steady_clock::now();
    ok = ok && driver.send(sender.sync(k, k == 1));
    const std::size_t n = ok ? driver.receive_cycle_answer(answer, k, heartbeats) : 0;
    const auto received = std::chrono::steady_clock::now();
    if (n == 0) {
      std::fprintf(stderr, "fc_cycle_bench: no answer to cycle %u\n", k);
      return 1;
    }
    for (std::size_t j = 0; j < n; ++j) {
      can::StatusMsg page;
      page.report = status;
      if (can::classify(answer[j].id) == can::MessageKind::kStatus &&
          can::decode(answer[j], page) == can::CodecStatus::kOk) {
        status = page.report;
      }
      advised += can::classify(answer[j].id) == can::MessageKind::kAdvisory ? 1U : 0U;
    }
    if (status.cycle != k || status.active_tracks != o.intruders) {
      std::fprintf(stderr,
                   "fc_cycle_bench: cycle %u answered as cycle %u with %u tracks (%s, %s)\n", k,
                   status.cycle, status.active_tracks, can::to_string(status.mode),
                   can::to_string(status.reason));
      return 1;
    }
    compute_us.push_back(status.last_cycle_us);
    round_trip_us.push_back(static_cast<std::uint32_t>(
        std::chrono::duration_cast<std::chrono::microseconds>(received - sent).count()));
  }
  driver.stop();

  std::printf(
      "fc_cycle_bench: %u sync-mode cycles, %u intruders, network 25 -> 7 x 512 -> 9, "
      "%s, look-ahead %u s, kernel %s, %u advisories, %u heartbeats passed over\n",
      o.cycles, o.intruders, o.int16 ? "int16" : "int8", o.lookahead_s, mlp::to_string(kernel->id),
      advised, heartbeats);
  report("cycle compute time, STATUS LastCycleTime (us)", compute_us);
  report("round trip on the host, SYNC to last STATUS page (us)", round_trip_us);
  std::printf(
      "STATUS MaxCycleTime %u us; budget 1000000 us (1 Hz): the largest cycle uses %.3f %%\n",
      status.max_cycle_us, 100.0 * status.max_cycle_us / 1e6);
  if (advised != o.cycles) {
    std::fprintf(stderr, "fc_cycle_bench: %u of %u cycles without an advisory (%s, %s)\n",
                 o.cycles - advised, o.cycles, can::to_string(status.mode),
                 can::to_string(status.reason));
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (!parse(argc, argv, o)) {
    return 2;
  }
  try {
    return run(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fc_cycle_bench: %s\n", e.what());
    return 1;
  }
}
