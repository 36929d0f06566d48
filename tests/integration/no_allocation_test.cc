// After a blob is armed, inference never touches the heap: every heap entry point of this test
// binary (global operator new/delete in all forms and the malloc family) is replaced by a
// counting version, and any call while the trap is set fails the test.
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <new>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "offline/export/blob_writer.h"
#include "runtime/core/blob/blob_loader.h"
#include "runtime/core/can/codec.h"
#include "runtime/core/mlp/dispatch.h"
#include "runtime/platform/linux/cycle_timer.h"
#include "runtime/platform/linux/event_loop.h"
#include "runtime/platform/linux/monotonic_clock.h"
#include "runtime/platform/linux/unix_transport.h"
#include "tests/unit/runtime/core/fc/fc_test_support.h"
#include "tools/harness/loop_driver.h"
#include "tools/harness/loop_setup.h"
#include "tools/harness/random_network.h"

// A dynamically linked binary replaces the malloc family by defining it (glibc supports that
// interposition) and forwards to glibc's internal entry points. A static binary cannot: static
// glibc defines malloc in the same object as those entry points, so there the linker redirects
// every reference instead (--wrap, see CMakeLists.txt), including libc's own.
#if defined(ACAS_WRAP_HEAP)
#define HEAP_HOOK(name) __wrap_##name
#define HEAP_REAL(name) __real_##name
#else
#define HEAP_HOOK(name) name
#define HEAP_REAL(name) __libc_##name
#endif

extern "C" {
void* HEAP_REAL(malloc)(std::size_t);
void* HEAP_REAL(calloc)(std::size_t, std::size_t);
void* HEAP_REAL(realloc)(void*, std::size_t);
void* HEAP_REAL(memalign)(std::size_t, std::size_t);
void HEAP_REAL(free)(void*);
}

namespace {

std::atomic<bool> g_trap{false};
std::atomic<long> g_trapped_calls{0};

void note_call() {
  if (g_trap.load(std::memory_order_relaxed)) {
    g_trapped_calls.fetch_add(1, std::memory_order_relaxed);
  }
}

void* checked(void* p) {
  if (p == nullptr) {
    throw std::bad_alloc();
  }
  return p;
}

}  // namespace

extern "C" {
void* HEAP_HOOK(malloc)(std::size_t n) {
  note_call();
  return HEAP_REAL(malloc)(n);
}
void* HEAP_HOOK(calloc)(std::size_t n, std::size_t size) {
  note_call();
  return HEAP_REAL(calloc)(n, size);
}
void* HEAP_HOOK(realloc)(void* p, std::size_t n) {
  note_call();
  return HEAP_REAL(realloc)(p, n);
}
void* HEAP_HOOK(memalign)(std::size_t alignment, std::size_t n) {
  note_call();
  return HEAP_REAL(memalign)(alignment, n);
}
void* HEAP_HOOK(aligned_alloc)(std::size_t alignment, std::size_t n) {
  note_call();
  return HEAP_REAL(memalign)(alignment, n);
}
int HEAP_HOOK(posix_memalign)(void** out, std::size_t alignment, std::size_t n) {
  note_call();
  *out = HEAP_REAL(memalign)(alignment, n);
  return *out == nullptr ? ENOMEM : 0;
}
void HEAP_HOOK(free)(void* p) {
  note_call();
  HEAP_REAL(free)(p);
}
}

void* operator new(std::size_t n) {
  return checked(HEAP_HOOK(malloc)(n));
}
void* operator new[](std::size_t n) {
  return checked(HEAP_HOOK(malloc)(n));
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  return HEAP_HOOK(malloc)(n);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  return HEAP_HOOK(malloc)(n);
}
void* operator new(std::size_t n, std::align_val_t a) {
  return checked(HEAP_HOOK(aligned_alloc)(static_cast<std::size_t>(a), n));
}
void* operator new[](std::size_t n, std::align_val_t a) {
  return checked(HEAP_HOOK(aligned_alloc)(static_cast<std::size_t>(a), n));
}
void operator delete(void* p) noexcept {
  HEAP_HOOK(free)(p);
}
void operator delete[](void* p) noexcept {
  HEAP_HOOK(free)(p);
}
void operator delete(void* p, std::size_t) noexcept {
  HEAP_HOOK(free)(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  HEAP_HOOK(free)(p);
}
void operator delete(void* p, std::align_val_t) noexcept {
  HEAP_HOOK(free)(p);
}
void operator delete[](void* p, std::align_val_t) noexcept {
  HEAP_HOOK(free)(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  HEAP_HOOK(free)(p);
}
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
  HEAP_HOOK(free)(p);
}

namespace acas {
namespace {

struct Trap {
  Trap() {
    g_trapped_calls = 0;
    g_trap = true;
  }
  ~Trap() { g_trap = false; }
};

// Keeps an allocation observable, so the compiler may not elide a new/delete or malloc/free pair.
void* volatile g_escape = nullptr;

TEST(NoAllocation, TheTrapSeesAllocations) {
  long seen = 0;
  {
    Trap trap;
    int* p = new int(3);
    g_escape = p;
    delete p;
    void* q = std::malloc(8);
    g_escape = q;
    std::free(q);
    seen = g_trapped_calls.load();
  }
  EXPECT_EQ(seen, 4);
}

void run_armed(const std::vector<std::uint16_t>& dims, std::size_t inferences) {
  const offline::SigningKey key = offline::generate_signing_key();
  const offline::QuantizedModel model = harness::random_network(dims, 11);
  offline::BlobContents contents;
  contents.model = &model;
  contents.golden_inputs.assign(2 * dims.front(), 0.25F);
  contents.manifest_json = "{}";
  const std::vector<std::uint8_t> bytes = offline::write_blob(contents, key);
  blob::TrustedKeys trusted;
  trusted.keys[0] = key.public_key;
  trusted.count = 1;
  const mlp::KernelOps* kernel = nullptr;
  ASSERT_EQ(
      mlp::select_kernel(mlp::kernel_request(nullptr).name, mlp::detect_cpu_features(), &kernel),
      mlp::DispatchStatus::kOk);
  std::vector<std::byte> arena(config::kArenaBytes);
  blob::Loader loader;
  ASSERT_EQ(loader.load(bytes, trusted, blob::kAnyObservation, *kernel, arena),
            blob::BlobStatus::kOk);
  ASSERT_EQ(loader.state(), blob::LoaderState::kArmed);

  // Inputs and outputs are prepared before the trap: the caller's buffers, like the flight
  // binary's static ones.
  std::vector<float> inputs(config::kMaxBatch * dims.front());
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> value(-1.5F, 1.5F);
  for (float& v : inputs) {
    v = value(rng);
  }
  std::vector<float> q(config::kMaxBatch * dims.back());
  mlp::Engine& engine = loader.engine();
  std::size_t done = 0;
  std::size_t failures = 0;
  std::uint32_t advisory_sum = 0;
  {
    Trap trap;
    for (std::size_t call = 0; done < inferences; ++call) {
      const std::size_t batch = call % 4 == 3 ? 32 : 1;  // both kernel paths
      const std::size_t offset = (call * 7) % (config::kMaxBatch - batch + 1);
      const std::span<const float> in(&inputs[offset * dims.front()], batch * dims.front());
      failures += engine.infer(in, batch, q) == mlp::EngineStatus::kOk ? 0 : 1;
      advisory_sum +=
          mlp::select_output(std::span<const float>(q.data(), dims.back()), engine.rule());
      done += batch;
    }
  }
  EXPECT_EQ(g_trapped_calls.load(), 0) << "heap calls after arming";
  EXPECT_EQ(failures, 0U);
  EXPECT_GE(done, inferences);
  ::testing::Test::RecordProperty("inferences", static_cast<int>(done));
  ::testing::Test::RecordProperty("kernel", mlp::to_string(kernel->id));
  EXPECT_LT(advisory_sum, done * dims.back());  // keeps the loop's work observable
}

TEST(NoAllocation, HundredThousandInferencesAfterArming) {
  run_armed({25, 64, 64, 64, 9}, 100000);
}

TEST(NoAllocation, PaperShapeAfterArming) {
  run_armed({25, 512, 512, 512, 512, 512, 512, 512, 9}, 2000);
}

// The platform's side of a cycle: wait, receive, time, send, over the Unix transport.
TEST(NoAllocation, TwentyThousandPlatformCycles) {
  platform::UnixTransport bus;
  platform::UnixTransport unit;
  ASSERT_EQ(platform::UnixTransport::make_pair(bus, {&platform::kAnyFrame, 1}, unit,
                                               {&platform::kAnyFrame, 1}),
            platform::TransportStatus::kOk);
  platform::EventLoop loop;
  ASSERT_EQ(loop.open(), platform::EventStatus::kOk);
  ASSERT_EQ(loop.watch(platform::EventSource::kTransport, unit.fd()), platform::EventStatus::kOk);
  platform::CycleTimer timer;
  ASSERT_EQ(timer.start(), platform::TimerStatus::kOk);
  ASSERT_EQ(loop.watch(platform::EventSource::kTimer, timer.fd()), platform::EventStatus::kOk);
  platform::CycleStopwatch stopwatch;
  constexpr std::uint32_t kCycles = 20000;
  std::uint32_t echoed = 0;
  {
    Trap trap;
    for (std::uint32_t cycle = 0; cycle < kCycles; ++cycle) {
      can::Frame frame;
      frame.id = cycle * 2654435761U & can::kMaxExtendedId;
      frame.dlc = static_cast<std::uint8_t>(cycle % 9);
      frame.data[0] = static_cast<std::uint8_t>(cycle);
      platform::ReadyEvents ready;
      bool ok = bus.send(frame) == platform::TransportStatus::kOk;
      ok = ok && loop.wait(platform::kMaxWaitMs, ready) == platform::EventStatus::kOk &&
           ready.transport;
      stopwatch.start();
      std::uint64_t expirations = 0;
      (void)timer.read(expirations);
      ok = ok && unit.receive(frame) == platform::TransportStatus::kOk &&
           unit.send(frame) == platform::TransportStatus::kOk &&
           bus.receive(frame) == platform::TransportStatus::kOk;
      (void)stopwatch.stop();
      echoed += ok ? 1U : 0U;
    }
  }
  EXPECT_EQ(g_trapped_calls.load(), 0) << "heap calls in the platform loop";
  EXPECT_EQ(echoed, kCycles);
  EXPECT_EQ(unit.counters().received, kCycles);
  EXPECT_EQ(stopwatch.cycles(), kCycles);
}

// The flight core's cycles with a full track table: frames in, 32 observations (64 with the
// blob's look-ahead), one batched inference, the multi-threat rule, the advisory, Q-value and
// status frames out.
class NoAllocationFlightCore : public ::testing::TestWithParam<std::uint8_t> {};

TEST_P(NoAllocationFlightCore, CyclesWithAFullTrackTable) {
  const offline::QuantizedModel model = fc::testing::observation_network({64, 64}, 17);
  const fc::testing::TestBlob blob = fc::testing::make_blob(model, GetParam());
  std::vector<std::byte> arena(config::kArenaBytes);
  auto core = std::make_unique<fc::FlightCore>();
  fc::CoreConfig config;
  config.timing = fc::TimingMode::kSync;
  ASSERT_EQ(core->configure(config), fc::CoreStatus::kOk);
  ASSERT_EQ(core->load_blob(blob.bytes, blob.trusted, fc::testing::best_kernel(), arena),
            blob::BlobStatus::kOk);
  harness::InputSender sender;
  constexpr std::uint32_t kCycles = 5000;
  std::uint32_t advised = 0;
  std::size_t frames_out = 0;
  {
    Trap trap;
    for (std::uint32_t k = 0; k < kCycles; ++k) {
      (void)core->on_frame(sender.ownship(fc::testing::cruising_ownship()));
      for (std::uint8_t id = 0; id < config::kMaxIntruders; ++id) {
        const obs::IntruderTrack t = fc::testing::head_on_intruder(
            3000.0F + 250.0F * static_cast<float>(id) - static_cast<float>(k % 40) * 60.0F);
        for (const can::Frame& f : sender.track(id, static_cast<std::uint8_t>(k % 16), t)) {
          (void)core->on_frame(f);
        }
      }
      (void)core->on_frame(sender.sync(k, k % 40 == 0));
      frames_out += core->run_cycle().size();
      frames_out += core->close_cycle(1).size();
      advised += core->last_cycle().advised && core->last_cycle().threats == 32 ? 1U : 0U;
    }
  }
  EXPECT_EQ(g_trapped_calls.load(), 0) << "heap calls in the flight core's cycles";
  EXPECT_EQ(advised, kCycles);
  EXPECT_EQ(frames_out, std::size_t{kCycles} * (fc::kMaxAdvisoryFrames + fc::kStatusFrames));
}

INSTANTIATE_TEST_SUITE_P(Lookahead, NoAllocationFlightCore, ::testing::Values(0, 5),
                         [](const ::testing::TestParamInfo<std::uint8_t>& info) {
                           return "horizon" + std::to_string(info.param) + "s";
                         });

// The real flight loop in its thread, driven over the Unix transport: both sides together.
TEST(NoAllocation, FlightLoopCyclesOverTheUnixTransport) {
  const offline::QuantizedModel model = fc::testing::observation_network({64, 64}, 19);
  const fc::testing::TestBlob blob = fc::testing::make_blob(model);
  const harness::BlobFiles files(blob.key);
  files.write_blob(blob.bytes);
  harness::LoopStorage storage(files, fc::testing::best_kernel());
  storage.options.log_fd = -1;
  harness::LoopDriver driver;
  ASSERT_TRUE(driver.start(*storage.core, storage.options));
  harness::InputSender sender;
  std::array<can::Frame, harness::kMaxAnswerFrames> answer{};
  std::uint32_t heartbeats = 0;
  const auto cycle = [&](std::uint32_t k) {
    bool ok = driver.send(sender.ownship(fc::testing::cruising_ownship()));
    for (std::uint8_t id = 0; id < 8; ++id) {
      const obs::IntruderTrack t =
          fc::testing::head_on_intruder(4000.0F + 500.0F * static_cast<float>(id));
      for (const can::Frame& f : sender.track(id, static_cast<std::uint8_t>(k % 16), t)) {
        ok = ok && driver.send(f);
      }
    }
    ok = ok && driver.send(sender.sync(k));
    return ok && driver.receive_cycle_answer(answer, k, heartbeats) == answer.size();
  };
  // From cycle 1: a heartbeat before the first SYNC carries cycle 0.
  for (std::uint32_t k = 1; k <= 3; ++k) {
    ASSERT_TRUE(cycle(k));
  }
  constexpr std::uint32_t kCycles = 3000;
  std::uint32_t answered = 0;
  {
    Trap trap;
    for (std::uint32_t k = 4; k < kCycles + 4; ++k) {
      answered += cycle(k) ? 1U : 0U;
    }
  }
  EXPECT_EQ(g_trapped_calls.load(), 0) << "heap calls in the flight loop";
  EXPECT_EQ(answered, kCycles);
  EXPECT_EQ(driver.stop(), platform::LoopExit::kPeerClosed);
}

// A day at 1 Hz: the real flight loop (what acas-fc runs) in sync mode for 86,400 cycles on the
// Unix socket pair, against a driver that plays 32 intruders with track churn and injects
// faults. What it shows: no heap call after arming; every SYNC answered, with an advisory or a
// STATUS whose reason says why not; no advisory from rejected data; STATUS counters equal to the
// faults injected; the armed blob kept while its file is replaced by a corrupt one and another.
// ACAS_SOAK_CYCLES shortens it (the soak label's own command runs the day).
class SoakDriver {
 public:
  static constexpr std::uint8_t kBogusTrack = 250;  // sent only in frames that fail their CRC

  explicit SoakDriver(std::uint64_t seed) : rng_(seed) {
    for (std::size_t i = 0; i < slots_.size(); ++i) {
      slots_[i].id = static_cast<std::uint8_t>(i + 1);
    }
    next_id_ = static_cast<std::uint8_t>(slots_.size() + 1);
  }

  // Frames of cycle k, SYNC last; returns false if the bus refused one.
  bool send_cycle(harness::LoopDriver& driver, std::uint32_t k, bool ownship_missing) {
    bool ok = true;
    if (!ownship_missing) {
      const can::Frame own = sender_.ownship(fc::testing::cruising_ownship());
      if (k % 97 == 0) {  // a payload bit flipped on the wire: the CRC no longer holds
        can::Frame bad = own;
        bad.data[4] ^= 0x10U;
        ok = ok && driver.send(bad);
        ++injected_crc;
      }
      if (k % 101 == 0) {  // VelNorth 2047.9 ft/s, beyond the DBC's 2000, with a valid CRC
        can::Frame bad = own;
        bad.data[2] = 0xFF;
        bad.data[3] = 0x7F;
        bad.data[0] = can::frame_crc(bad);
        ok = ok && driver.send(bad);
        ++injected_range;
      }
      ok = ok && driver.send(own);
      if (k % 89 == 0) {  // the same frame again: a repeated rolling counter
        ok = ok && driver.send(own);
        ++injected_repeats;
      }
    }
    for (std::size_t i = 0; i < slots_.size(); ++i) {
      ok = ok && play_slot(driver, slots_[i], k, i);
    }
    if (k % 113 == 0) {  // a close, head-on track whose frame fails its CRC: never a threat
      // From a sender of its own: a frame the codec refuses moves no rolling-counter check.
      can::Frame bogus = bogus_sender_.track(kBogusTrack, static_cast<std::uint8_t>(k % 16),
                                             fc::testing::head_on_intruder(1200.0F))[0];
      bogus.data[5] ^= 0x01U;
      ok = ok && driver.send(bogus);
      ++injected_crc;
    }
    // Tracks silent past the coast time are dropped when cycle k begins (a run of hiccups
    // can do it too).
    expected_drops += dropping(k);
    return ok && driver.send(sender_.sync(k, k == 1));
  }

  // A SYNC alone (before arming), through the same sender so its rolling counter runs on.
  bool send_sync(harness::LoopDriver& driver, std::uint32_t k) {
    return driver.send(sender_.sync(k, false));
  }

  // Tracks the table holds in cycle k (updated within the coast time): the STATUS count.
  std::size_t present(std::uint32_t k) const {
    std::size_t n = 0;
    for (const Slot& s : slots_) {
      n += s.seen && k - s.last_update <= kCoastCycles ? 1U : 0U;
    }
    return n;
  }
  // Tracks whose coast time ends with cycle k's start.
  std::uint32_t dropping(std::uint32_t k) const {
    std::uint32_t n = 0;
    for (const Slot& s : slots_) {
      n += s.seen && k - s.last_update == kCoastCycles + 1 ? 1U : 0U;
    }
    return n;
  }
  bool holds(std::uint8_t id, std::uint32_t k) const {
    for (const Slot& s : slots_) {
      if (s.seen && s.id == id && k - s.last_update <= kCoastCycles) {
        return true;
      }
    }
    return false;
  }

  std::uint32_t injected_crc = 0;
  std::uint32_t injected_range = 0;
  std::uint32_t injected_repeats = 0;
  std::uint32_t expected_drops = 0;

 private:
  static constexpr std::uint32_t kCoastCycles = 3;  // tracks::TrackConfig's default

  struct Slot {
    std::uint8_t id = 0;
    std::uint8_t sequence = 0;
    bool seen = false;
    std::uint32_t last_update = 0;
    std::uint32_t silent_until = 0;  // no update before this cycle
    bool renew = false;              // a new track (new id) after the silence
  };

  bool play_slot(harness::LoopDriver& driver, Slot& s, std::uint32_t k, std::size_t index) {
    if (k < s.silent_until) {
      return true;
    }
    if (s.renew) {
      s.renew = false;
      s.seen = false;
      s.id = fresh_id();
    }
    std::uniform_int_distribution<int> roll(0, 999);
    const int r = roll(rng_);
    if (s.seen && r < 25) {  // a tracker's hiccup: 1 - 3 cycles without an update, coasted
      s.silent_until = k + 1 + static_cast<std::uint32_t>(r % 3);
      return true;
    }
    if (s.seen && r < 30) {  // the track ends; after 5 - 24 cycles another appears in the slot
      s.silent_until = k + 5 + static_cast<std::uint32_t>(r % 20);
      s.renew = true;
      return true;
    }
    const float f = static_cast<float>(index);
    const float t = static_cast<float>(k % 50);
    const obs::IntruderTrack track{7000.0F - 180.0F * f - 60.0F * t,
                                   -4000.0F + 250.0F * f,
                                   -600.0F + 40.0F * f,
                                   -150.0F + 5.0F * f,
                                   40.0F - 2.5F * f,
                                   (index % 2 == 0 ? 1.0F : -1.0F) * 4.0F};
    s.sequence = static_cast<std::uint8_t>((s.sequence + 1) % 16);
    for (const can::Frame& frame : sender_.track(s.id, s.sequence, track)) {
      if (!driver.send(frame)) {
        return false;
      }
    }
    s.seen = true;
    s.last_update = k;
    return true;
  }

  // The next id in 1..240 (never kBogusTrack) that no slot holds.
  std::uint8_t fresh_id() {
    for (;;) {
      const std::uint8_t id = next_id_;
      next_id_ = static_cast<std::uint8_t>(next_id_ % 240 + 1);
      bool used = false;
      for (const Slot& s : slots_) {
        used = used || s.id == id;
      }
      if (!used) {
        return id;
      }
    }
  }

  std::mt19937_64 rng_;
  harness::InputSender sender_;
  harness::InputSender bogus_sender_;
  std::array<Slot, config::kMaxIntruders> slots_{};
  std::uint8_t next_id_ = 0;
};

// The answer to one SYNC, decoded without the heap.
struct Answer {
  bool complete = false;
  bool advised = false;
  can::AdvisoryMsg advisory;
  can::StatusReport status;
};

Answer read_answer(harness::LoopDriver& driver, can::StatusReport previous, std::uint32_t cycle,
                   std::uint32_t& heartbeats) {
  std::array<can::Frame, harness::kMaxAnswerFrames> frames{};
  Answer a;
  const std::size_t n = driver.receive_cycle_answer(frames, cycle, heartbeats);
  a.complete = n > 0;
  a.status = previous;
  for (std::size_t i = 0; i < n; ++i) {
    const can::MessageKind kind = can::classify(frames[i].id);
    if (kind == can::MessageKind::kAdvisory) {
      a.advised = can::decode(frames[i], a.advisory) == can::CodecStatus::kOk;
    } else if (kind == can::MessageKind::kStatus) {
      can::StatusMsg page;
      page.report = a.status;
      a.complete = a.complete && can::decode(frames[i], page) == can::CodecStatus::kOk;
      a.status = page.report;
    }
  }
  return a;
}

TEST(Soak, ADayOfCyclesWithTrackChurnAndFaults) {
  const char* env = std::getenv("ACAS_SOAK_CYCLES");
  const std::uint32_t cycles = env != nullptr ? static_cast<std::uint32_t>(std::atoi(env)) : 86400;
  ASSERT_GE(cycles, 1000U) << "ACAS_SOAK_CYCLES below 1000 would not reach every fault";
  const offline::QuantizedModel model = fc::testing::observation_network({64, 64}, 23);
  const fc::testing::TestBlob blob = fc::testing::make_blob(model);
  // The corrupt file: one byte of the good blob flipped (its signature no longer holds); the
  // replacement: another good blob under the same key.
  std::vector<std::uint8_t> corrupt = blob.bytes;
  corrupt[corrupt.size() / 2] ^= 0x40U;
  const offline::QuantizedModel other_model = fc::testing::observation_network({64, 64}, 29);
  offline::BlobContents other_contents;
  other_contents.model = &other_model;
  other_contents.golden_inputs.assign(obs::kFeatureCount, 0.25F);
  other_contents.manifest_json = "{}";
  const std::vector<std::uint8_t> other = offline::write_blob(other_contents, blob.key);

  const harness::BlobFiles files(blob.key);
  files.write_blob(corrupt);  // the run starts on a corrupt file: FAULT, heartbeat, no advisory
  harness::LoopStorage storage(files, fc::testing::best_kernel());
  storage.options.log_fd = -1;
  storage.options.cycle_period_ns = 200'000'000;  // the timer's retries of the blob file
  storage.options.blob_retry_cycles = 1;
  harness::LoopDriver driver;
  ASSERT_TRUE(driver.start(*storage.core, storage.options));
  SoakDriver soak(31);

  // Before arming: the corrupt file is refused and reported, every SYNC still answered.
  can::StatusReport status;
  std::uint32_t k = 0;
  std::uint32_t heartbeats = 0;  // sent on ticks that saw no SYNC: this driver stalled a period
  bool faulted = false;
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(soak.send_sync(driver, ++k));
    const Answer a = read_answer(driver, status, k, heartbeats);
    ASSERT_TRUE(a.complete);
    status = a.status;
    faulted = faulted || (status.mode == can::Mode::kFault &&
                          status.reason == can::StatusReason::kBlobRejected && !a.advised);
  }
  EXPECT_TRUE(faulted) << "a corrupt blob file was not reported as rejected";
  files.write_blob(blob.bytes);
  for (int i = 0; i < 50 && status.mode == can::Mode::kFault; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    ASSERT_TRUE(soak.send_sync(driver, ++k));
    const Answer a = read_answer(driver, status, k, heartbeats);
    ASSERT_TRUE(a.complete);
    status = a.status;
  }
  ASSERT_NE(status.mode, can::Mode::kFault) << "the good blob did not arm";
  const std::uint32_t armed_blob = status.blob_id;
  const can::StatusReport before = status;

  std::uint32_t answered = 0;
  std::uint32_t advised = 0;
  std::uint32_t unexplained = 0;          // no advisory and a nominal STATUS
  std::uint32_t advised_on_rejected = 0;  // an advisory without ownship, or on a track not held
  std::uint32_t wrong_track_count = 0;
  std::uint32_t wrong_cycle = 0;
  std::uint32_t blob_changed = 0;
  std::uint32_t missing_ownship_cycles = 0;
  std::uint32_t silent_since = 0;
  {
    Trap trap;
    for (std::uint32_t c = 1; c <= cycles; ++c) {
      // Ownship state lost for 6 cycles every 5,000.
      const bool missing = c % 5000 >= 4994;
      missing_ownship_cycles += missing ? 1U : 0U;
      silent_since = missing ? (silent_since == 0 ? c : silent_since) : 0;
      if (c == cycles / 3) {
        files.write_blob(corrupt);
      } else if (c == cycles / 3 + 50) {
        files.write_blob(other);
      } else if (c == cycles / 2) {
        // The bus master goes quiet for over two periods: the unit heartbeats meanwhile, then
        // answers the next SYNC as before.
        std::this_thread::sleep_for(std::chrono::milliseconds(450));
      }
      if (!soak.send_cycle(driver, c, missing)) {
        break;
      }
      const Answer a = read_answer(driver, status, c, heartbeats);
      if (!a.complete) {
        break;
      }
      status = a.status;
      ++answered;
      wrong_cycle += status.cycle == c ? 0U : 1U;
      blob_changed += status.blob_id == armed_blob ? 0U : 1U;
      if (a.advised) {
        ++advised;
        // Two cycles into a loss the ownship state is too old: advising would use it.
        advised_on_rejected += silent_since != 0 && c - silent_since >= 1 ? 1U : 0U;
        advised_on_rejected +=
            a.advisory.alert && (a.advisory.threat_id == SoakDriver::kBogusTrack ||
                                 !soak.holds(a.advisory.threat_id, c))
                ? 1U
                : 0U;
        wrong_track_count += status.active_tracks == soak.present(c) ? 0U : 1U;
      } else {
        unexplained += status.reason == can::StatusReason::kNone ? 1U : 0U;
      }
    }
  }
  const long heap_calls = g_trapped_calls.load();
  EXPECT_EQ(driver.stop(), platform::LoopExit::kPeerClosed);
  EXPECT_EQ(heap_calls, 0) << "heap calls after arming";
  EXPECT_EQ(answered, cycles) << "a SYNC without its answer";
  EXPECT_EQ(wrong_cycle, 0U);
  EXPECT_EQ(unexplained, 0U) << "cycles without an advisory whose STATUS gives no reason";
  EXPECT_EQ(advised_on_rejected, 0U);
  EXPECT_EQ(wrong_track_count, 0U) << "STATUS track count other than the tracks held";
  EXPECT_EQ(blob_changed, 0U) << "the armed blob changed when its file was replaced";
  EXPECT_GE(heartbeats, 1U) << "no heartbeat while the driver was quiet for two periods";
  EXPECT_GT(advised, cycles - missing_ownship_cycles - cycles / 100);
  const auto delta = [&](can::FrameCounter f) {
    return static_cast<std::uint32_t>(status.frames[static_cast<std::size_t>(f)] -
                                      before.frames[static_cast<std::size_t>(f)]);
  };
  EXPECT_EQ(delta(can::FrameCounter::kRejectedCrc), soak.injected_crc);
  EXPECT_EQ(delta(can::FrameCounter::kRejectedRange), soak.injected_range);
  EXPECT_EQ(delta(can::FrameCounter::kRejectedCounter), soak.injected_repeats);
  EXPECT_EQ(static_cast<std::uint32_t>(status.tracks_dropped - before.tracks_dropped),
            soak.expected_drops);
  for (const can::FrameCounter f :
       {can::FrameCounter::kRejectedStale, can::FrameCounter::kRejectedLength,
        can::FrameCounter::kRejectedReserved, can::FrameCounter::kRejectedUnknownId,
        can::FrameCounter::kRejectedFormat, can::FrameCounter::kRejectedCapacity,
        can::FrameCounter::kTxFailures, can::FrameCounter::kRxOverruns}) {
    EXPECT_EQ(delta(f), 0U) << can::to_string(f);
  }
  std::printf(
      "soak: %u cycles answered, %u advisories; injected %u CRC, %u range, %u repeated-counter "
      "faults, %u track drops, %u cycles without ownship, the blob file replaced twice; STATUS "
      "counted %u / %u / %u / %u; heap calls after arming %ld; %u heartbeats while the driver "
      "stalled\n",
      answered, advised, soak.injected_crc, soak.injected_range, soak.injected_repeats,
      soak.expected_drops, missing_ownship_cycles, delta(can::FrameCounter::kRejectedCrc),
      delta(can::FrameCounter::kRejectedRange), delta(can::FrameCounter::kRejectedCounter),
      static_cast<std::uint32_t>(status.tracks_dropped - before.tracks_dropped), heap_calls,
      heartbeats);
}

}  // namespace
}  // namespace acas
