// The paper's network (25 -> 7 x 512 -> 9, random weights) on every kernel this CPU runs, in both
// precisions (int8/, int16/: mlp::Precision), beside baselines of the same shape:
//   eigen_f32    Eigen float32 (preallocated, noalias products, ReLU), built with -march=native
//   naive_f32    a plain float triple loop
//   stream_read  the widest vector loads this build has (AVX-512, AVX2, NEON, else 64-bit words)
//                of exactly as many bytes as the packed int8 weights: the floor that batch 1,
//                which must read every weight once per inference, cannot beat;
//                stream_read16 the same for the int16 weights (twice the bytes).
// The quantized paths time Engine::run_quantized (quantized inputs in, int32 accumulators out),
// i.e. the kernels and the engine's layer loop without the float input normalisation.
//
// Every benchmark reports `per_inference` (seconds per batch row) and items/s = batch rows/s;
// stream_read reports bytes/s. tools/bench/ratios.py prints the ratios from
// --benchmark_format=json.
#include <benchmark/benchmark.h>

// GCC 12's AVX-512 headers trip its own -W(maybe-)uninitialized once inlined (GCC bug 105593,
// fixed in GCC 13); silenced for these headers only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#if defined(__x86_64__)
#include <immintrin.h>
#elif defined(__aarch64__)
#include <arm_neon.h>
#endif

#include <Eigen/Core>
#pragma GCC diagnostic pop
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "runtime/core/mlp/dispatch.h"
#include "runtime/core/mlp/engine.h"
#include "runtime/core/mlp/kernels/packed_layout.h"
#include "tools/harness/random_network.h"

namespace {

using acas::mlp::Engine;
using acas::mlp::KernelId;
using acas::mlp::KernelOps;

const std::vector<std::uint16_t> kPaperDims = {25, 512, 512, 512, 512, 512, 512, 512, 9};
constexpr std::uint64_t kSeed = 20240611;
constexpr std::size_t kBatches[] = {1, 32};

const acas::offline::QuantizedModel& paper_model() {
  static const acas::offline::QuantizedModel model =
      acas::harness::random_network(kPaperDims, kSeed);
  return model;
}

const acas::offline::QuantizedModel& paper_model16() {
  static const acas::offline::QuantizedModel model =
      acas::harness::random_network16(kPaperDims, kSeed);
  return model;
}

// Packed weight bytes of the whole network, the same for every optimized kernel.
std::size_t packed_weight_bytes(acas::mlp::Precision precision) {
  std::size_t bytes = 0;
  for (const auto& layer : paper_model().layers) {
    bytes += precision == acas::mlp::Precision::kInt16
                 ? acas::mlp::packed::weight_bytes16(layer.inputs, layer.outputs)
                 : acas::mlp::packed::weight_bytes(layer.inputs, layer.outputs);
  }
  return bytes;
}

void set_per_inference(benchmark::State& state, std::size_t batch) {
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * batch));
  state.counters["per_inference"] =
      benchmark::Counter(static_cast<double>(batch), benchmark::Counter::kIsIterationInvariantRate |
                                                         benchmark::Counter::kInvert);
}

struct AlignedBytes {
  explicit AlignedBytes(std::size_t bytes)
      : storage(new std::byte[bytes + 64]()),
        data(reinterpret_cast<std::byte*>((reinterpret_cast<std::uintptr_t>(storage.get()) + 63) /
                                          64 * 64)),
        size(bytes) {}
  std::unique_ptr<std::byte[]> storage;
  std::byte* data;
  std::size_t size;
};

template <acas::mlp::Precision P>
void bm_quantized(benchmark::State& state, KernelId id) {
  constexpr bool kWide = P == acas::mlp::Precision::kInt16;
  const auto batch = static_cast<std::size_t>(state.range(0));
  const KernelOps& kernel = *acas::mlp::kernel_ops(id);
  const acas::mlp::ModelView view = (kWide ? paper_model16() : paper_model()).view();
  AlignedBytes arena(acas::mlp::arena_bytes_needed(view, kernel));
  Engine engine;
  if (engine.init(view, kernel, std::span<std::byte>(arena.data, arena.size)) !=
      acas::mlp::EngineStatus::kOk) {
    state.SkipWithError("engine init failed");
    return;
  }
  using Input = std::conditional_t<kWide, std::int16_t, std::int8_t>;
  std::vector<Input> x;
  if constexpr (kWide) {
    x = acas::harness::random_inputs16(batch, kPaperDims.front(), kSeed + 1);
  } else {
    const auto bytes = acas::harness::random_inputs(batch, kPaperDims.front(), kSeed + 1);
    x.assign(bytes.begin(), bytes.end());  // first-layer inputs are int8
  }
  std::vector<std::int32_t> acc(batch * engine.output_dim());
  for (auto _ : state) {
    if (engine.run_quantized(std::span<const Input>(x), batch, acc) !=
        acas::mlp::EngineStatus::kOk) {
      state.SkipWithError("run_quantized failed");
      return;
    }
    benchmark::DoNotOptimize(acc.data());
    benchmark::ClobberMemory();
  }
  set_per_inference(state, batch);
}

// The same network in float32: weights are the int8 ones scaled, so the shapes and the amount of
// arithmetic are identical; the values do not affect the timing.
struct FloatNetwork {
  std::vector<Eigen::MatrixXf> weights;  // outputs x inputs
  std::vector<Eigen::VectorXf> bias;
  explicit FloatNetwork(const acas::offline::QuantizedModel& model) {
    for (const auto& layer : model.layers) {
      Eigen::MatrixXf w(layer.outputs, layer.inputs);
      for (std::size_t o = 0; o < layer.outputs; ++o) {
        for (std::size_t i = 0; i < layer.inputs; ++i) {
          w(o, i) = static_cast<float>(layer.weights[o * layer.inputs + i]) / 127.0F;
        }
      }
      Eigen::VectorXf b(layer.outputs);
      for (std::size_t o = 0; o < layer.outputs; ++o) {
        b(o) = static_cast<float>(layer.bias[o]) / (127.0F * 127.0F);
      }
      weights.push_back(std::move(w));
      bias.push_back(std::move(b));
    }
  }
};

Eigen::MatrixXf float_inputs(std::size_t batch) {
  const auto x = acas::harness::random_inputs(batch, kPaperDims.front(), kSeed + 1);
  Eigen::MatrixXf m(kPaperDims.front(), batch);  // one column per batch row
  for (std::size_t b = 0; b < batch; ++b) {
    for (std::size_t i = 0; i < kPaperDims.front(); ++i) {
      const auto q = static_cast<std::int8_t>(x[b * kPaperDims.front() + i]);  // int8 inputs
      m(i, b) = static_cast<float>(q) / 127.0F;
    }
  }
  return m;
}

void bm_eigen(benchmark::State& state) {
  const auto batch = static_cast<std::size_t>(state.range(0));
  const FloatNetwork net(paper_model());
  const Eigen::MatrixXf input = float_inputs(batch);
  std::vector<Eigen::MatrixXf> act;  // act[l] = output of layer l, preallocated
  for (const auto& w : net.weights) {
    act.emplace_back(w.rows(), batch);
  }
  const std::size_t layers = net.weights.size();
  for (auto _ : state) {
    for (std::size_t l = 0; l < layers; ++l) {
      const Eigen::MatrixXf& in = l == 0 ? input : act[l - 1];
      act[l].noalias() = net.weights[l] * in;
      act[l].colwise() += net.bias[l];
      if (l + 1 < layers) {
        act[l] = act[l].cwiseMax(0.0F);
      }
    }
    benchmark::DoNotOptimize(act.back().data());
    benchmark::ClobberMemory();
  }
  set_per_inference(state, batch);
}

void bm_naive(benchmark::State& state) {
  const auto batch = static_cast<std::size_t>(state.range(0));
  const auto& model = paper_model();
  std::vector<std::vector<float>> w;
  std::vector<std::vector<float>> bias;
  for (const auto& layer : model.layers) {
    w.emplace_back(layer.weights.begin(), layer.weights.end());
    bias.emplace_back(layer.bias.begin(), layer.bias.end());
  }
  std::vector<float> a(batch * 512);
  std::vector<float> b(batch * 512);
  const Eigen::MatrixXf input = float_inputs(batch);
  for (auto _ : state) {
    std::copy(input.data(), input.data() + input.size(), a.begin());
    for (std::size_t l = 0; l < model.layers.size(); ++l) {
      const std::size_t in = model.layers[l].inputs;
      const std::size_t out = model.layers[l].outputs;
      const bool hidden = l + 1 < model.layers.size();
      for (std::size_t r = 0; r < batch; ++r) {
        for (std::size_t o = 0; o < out; ++o) {
          float sum = bias[l][o];
          for (std::size_t i = 0; i < in; ++i) {
            sum += w[l][o * in + i] * a[r * in + i];
          }
          b[r * out + o] = hidden && sum < 0.0F ? 0.0F : sum;
        }
      }
      std::swap(a, b);
    }
    benchmark::DoNotOptimize(a.data());
    benchmark::ClobberMemory();
  }
  set_per_inference(state, batch);
}

// Reads the whole buffer with the widest loads the build has into 8 independent accumulators (the
// sum is consumed, so the loads cannot be dropped): what batch 1 costs if the arithmetic were
// free. One 64-byte block is one zmm, two ymm, four NEON q registers, or eight 64-bit words.
inline void add_block(std::uint64_t* acc, const std::byte* block) {
#if defined(__AVX512F__)
  __m512i sum = _mm512_loadu_si512(acc);
  sum = _mm512_add_epi64(sum, _mm512_load_si512(block));
  _mm512_storeu_si512(acc, sum);
#elif defined(__AVX2__)
  for (int h = 0; h < 2; ++h) {
    auto* a = reinterpret_cast<__m256i*>(acc + 4 * h);
    const auto* b = reinterpret_cast<const __m256i*>(block + 32 * h);
    _mm256_storeu_si256(a, _mm256_add_epi64(_mm256_loadu_si256(a), _mm256_load_si256(b)));
  }
#elif defined(__aarch64__)
  for (int q = 0; q < 4; ++q) {
    vst1q_u64(acc + 2 * q,
              vaddq_u64(vld1q_u64(acc + 2 * q),
                        vld1q_u64(reinterpret_cast<const std::uint64_t*>(block + 16 * q))));
  }
#else
  for (int w = 0; w < 8; ++w) {
    std::uint64_t v = 0;
    std::memcpy(&v, block + 8 * w, sizeof(v));
    acc[w] += v;
  }
#endif
}

void bm_stream(benchmark::State& state, acas::mlp::Precision precision) {
  const std::size_t bytes = packed_weight_bytes(precision);
  AlignedBytes buffer(bytes);
  for (std::size_t i = 0; i < bytes; ++i) {
    buffer.data[i] = static_cast<std::byte>(i * 131 + 7);
  }
  const std::size_t blocks = bytes / 64;
  for (auto _ : state) {
    // 8 blocks side by side: 8 independent chains, as the kernels' split accumulators.
    alignas(64) std::uint64_t acc[8][8] = {};
    std::size_t i = 0;
    for (; i + 8 <= blocks; i += 8) {
      for (int k = 0; k < 8; ++k) {
        add_block(acc[k], buffer.data + (i + k) * 64);
      }
    }
    for (; i < blocks; ++i) {
      add_block(acc[0], buffer.data + i * 64);
    }
    std::uint64_t total = 0;
    for (const auto& a : acc) {
      for (const std::uint64_t v : a) {
        total += v;
      }
    }
    benchmark::DoNotOptimize(total);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes));
  set_per_inference(state, 1);
  state.counters["bytes"] = static_cast<double>(bytes);
}

}  // namespace

int main(int argc, char** argv) {
  // Every row is one thread: the int8 engine runs on one, and offline code is built with OpenMP,
  // which would otherwise let Eigen's float baseline take both cores.
  Eigen::setNbThreads(1);
  const acas::mlp::CpuFeatures cpu = acas::mlp::detect_cpu_features();
  for (KernelId id : {KernelId::kReference, KernelId::kAvx2, KernelId::kAvx512Vnni, KernelId::kNeon,
                      KernelId::kNeonDot}) {
    if (!acas::mlp::kernel_available(id, cpu)) {
      continue;
    }
    for (auto* bm :
         {benchmark::RegisterBenchmark((std::string("int8/") + acas::mlp::to_string(id)).c_str(),
                                       bm_quantized<acas::mlp::Precision::kInt8>, id),
          benchmark::RegisterBenchmark((std::string("int16/") + acas::mlp::to_string(id)).c_str(),
                                       bm_quantized<acas::mlp::Precision::kInt16>, id)}) {
      bm->ArgName("batch");
      for (std::size_t batch : kBatches) {
        bm->Arg(static_cast<std::int64_t>(batch));
      }
    }
  }
  for (auto* bm : {benchmark::RegisterBenchmark("eigen_f32", bm_eigen),
                   benchmark::RegisterBenchmark("naive_f32", bm_naive)}) {
    bm->ArgName("batch");
    for (std::size_t batch : kBatches) {
      bm->Arg(static_cast<std::int64_t>(batch));
    }
  }
  benchmark::RegisterBenchmark("stream_read", bm_stream, acas::mlp::Precision::kInt8);
  benchmark::RegisterBenchmark("stream_read16", bm_stream, acas::mlp::Precision::kInt16);
  benchmark::AddCustomContext("packed_weight_bytes",
                              std::to_string(packed_weight_bytes(acas::mlp::Precision::kInt8)));
  benchmark::AddCustomContext("packed_weight_bytes16",
                              std::to_string(packed_weight_bytes(acas::mlp::Precision::kInt16)));
  benchmark::AddCustomContext("eigen_simd", Eigen::SimdInstructionSetsInUse());
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) {
    return 1;
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
