// After a blob is armed, inference never touches the heap: every heap entry point of this test
// binary (global operator new/delete in all forms and the malloc family) is replaced by a
// counting version, and any call while the trap is set fails the test.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <memory>
#include <new>
#include <random>
#include <string>
#include <vector>

#include "offline/export/blob_writer.h"
#include "runtime/core/blob/blob_loader.h"
#include "runtime/core/mlp/dispatch.h"
#include "runtime/platform/linux/cycle_timer.h"
#include "runtime/platform/linux/event_loop.h"
#include "runtime/platform/linux/monotonic_clock.h"
#include "runtime/platform/linux/unix_transport.h"
#include "tests/unit/fc/fc_test_support.h"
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
  ASSERT_EQ(mlp::select_kernel(std::getenv("ACAS_KERNEL"), mlp::detect_cpu_features(), &kernel),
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

// The flight core's cycles with a full track table: frames in, 32 observations, one batched
// inference, the multi-threat rule, the advisory, Q-value and status frames out.
TEST(NoAllocation, FlightCoreCyclesWithAFullTrackTable) {
  const offline::QuantizedModel model = fc::testing::observation_network({64, 64}, 17);
  const fc::testing::TestBlob blob = fc::testing::make_blob(model);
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
    return ok && driver.receive_answer(answer) == answer.size();
  };
  for (std::uint32_t k = 0; k < 3; ++k) {
    ASSERT_TRUE(cycle(k));
  }
  constexpr std::uint32_t kCycles = 3000;
  std::uint32_t answered = 0;
  {
    Trap trap;
    for (std::uint32_t k = 3; k < kCycles + 3; ++k) {
      answered += cycle(k) ? 1U : 0U;
    }
  }
  EXPECT_EQ(g_trapped_calls.load(), 0) << "heap calls in the flight loop";
  EXPECT_EQ(answered, kCycles);
  EXPECT_EQ(driver.stop(), platform::LoopExit::kPeerClosed);
}

}  // namespace
}  // namespace acas
