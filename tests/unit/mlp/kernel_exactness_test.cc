// Every optimized kernel built for this architecture and supported by this CPU must equal the
// reference kernel bit for bit (TensorFlow Lite Micro's rule), on every shape and value range.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "runtime/core/mlp/dispatch.h"
#include "runtime/core/mlp/engine.h"
#include "tests/support/random_network.h"

namespace acas::mlp {
namespace {

using config::kRowBlock;
using config::round_up;
using testing::random_inputs;
using testing::random_network;
using testing::Values;

std::vector<KernelId> optimized_kernels() {
  std::vector<KernelId> ids;
  const CpuFeatures cpu = detect_cpu_features();
  for (KernelId id :
       {KernelId::kAvx2, KernelId::kAvx512Vnni, KernelId::kNeon, KernelId::kNeonDot}) {
    if (kernel_available(id, cpu)) {
      ids.push_back(id);
    }
  }
  return ids;
}

struct ArenaBuffer {
  explicit ArenaBuffer(std::size_t bytes) : storage(bytes + config::kAlignment) {}
  std::span<std::byte> span() { return {storage.data(), storage.size()}; }
  std::vector<std::byte> storage;
};

std::vector<std::int32_t> run(const offline::QuantizedModel& model, const KernelOps& kernel,
                              const std::vector<std::uint8_t>& bytes, std::size_t batch) {
  const std::vector<std::int8_t> x(bytes.begin(), bytes.end());  // first-layer inputs are int8
  const ModelView view = model.view();
  ArenaBuffer arena(arena_bytes_needed(view, kernel));
  Engine engine;
  EXPECT_EQ(engine.init(view, kernel, arena.span()), EngineStatus::kOk);
  std::vector<std::int32_t> acc(batch * model.output_dim());
  EXPECT_EQ(engine.run_quantized(x, batch, acc), EngineStatus::kOk);
  return acc;
}

class KernelExactness : public ::testing::TestWithParam<KernelId> {
 protected:
  const KernelOps& kernel() const { return *kernel_ops(GetParam()); }

  void expect_network_matches(const std::vector<std::uint16_t>& dims, std::size_t batch,
                              std::uint64_t seed, Values values) {
    SCOPED_TRACE("seed " + std::to_string(seed) + " batch " + std::to_string(batch));
    const auto model = random_network(dims, seed, values);
    const auto x = random_inputs(batch, dims.front(), seed + 1, false, values);
    EXPECT_EQ(run(model, kernel(), x, batch),
              run(model, *kernel_ops(KernelId::kReference), x, batch));
  }
};

// One hidden layer called directly, so its uint8 outputs (not just the last accumulators) and
// the zero padding are compared, for int8 (first-layer) and uint8 (later-layer) inputs.
TEST_P(KernelExactness, HiddenLayerOutputsAndPaddingMatch) {
  const std::uint16_t widths[] = {1,  2,  3,  4,  5,  7,   8,   15,  16,  17, 31,
                                  32, 33, 63, 64, 65, 100, 255, 256, 511, 512};
  std::uint64_t seed = 100;
  for (std::uint16_t in : widths) {
    for (std::uint16_t out : {std::uint16_t{1}, std::uint16_t{9}, std::uint16_t{16}, in}) {
      for (bool hidden_inputs : {false, true}) {
        for (Values values : {Values::kTypical, Values::kSaturating}) {
          ++seed;
          SCOPED_TRACE("in " + std::to_string(in) + " out " + std::to_string(out) + " seed " +
                       std::to_string(seed));
          // Two layers so that the first is a hidden one; it is what we call.
          const auto model = random_network({in, out, 1}, seed, values);
          const ModelView view = model.view();
          const LayerView& src = view.layers[0];
          const std::size_t stride = round_up(std::max(in, out), config::kAlignment);
          const std::size_t rows = round_up(out, kRowBlock);
          const std::size_t batch = 1 + seed % 9;
          auto raw = random_inputs(batch, in, seed, hidden_inputs, values);
          std::vector<std::uint8_t> x(batch * stride, 0);
          for (std::size_t b = 0; b < batch; ++b) {
            std::memcpy(&x[b * stride], &raw[b * in], in);
          }
          std::vector<std::int32_t> multiplier(rows, 0);
          std::vector<std::int32_t> shift(rows, kMinShift);
          std::copy(src.multiplier, src.multiplier + out, multiplier.begin());
          std::copy(src.shift, src.shift + out, shift.begin());
          auto layer_out = [&](const KernelOps& k) {
            std::vector<std::int8_t> weights(k.weight_bytes(in, out) + 64);
            std::vector<std::int32_t> bias(rows);
            // Kernels may use aligned loads: give them 64-byte aligned weights.
            auto* w = reinterpret_cast<std::int8_t*>(
                round_up(reinterpret_cast<std::uintptr_t>(weights.data()), 64));
            k.prepare(src, !hidden_inputs, w, bias.data());
            const PreparedLayer layer{
                in, out, w, bias.data(), multiplier.data(), shift.data(), !hidden_inputs};
            std::vector<std::uint8_t> y(batch * stride, 0x55);
            k.hidden_layer(layer, x.data(), stride, batch, y.data(), stride);
            std::vector<std::uint8_t> written;
            for (std::size_t b = 0; b < batch; ++b) {
              written.insert(written.end(), y.begin() + b * stride, y.begin() + b * stride + rows);
            }
            return written;
          };
          const auto expected = layer_out(*kernel_ops(KernelId::kReference));
          EXPECT_EQ(layer_out(kernel()), expected);
          for (std::size_t b = 0; b < batch; ++b) {
            for (std::size_t o = out; o < rows; ++o) {
              EXPECT_EQ(expected[b * rows + o], 0);
            }
          }
        }
      }
    }
  }
}

TEST_P(KernelExactness, PaperShapeAtEveryBatchSize) {
  const std::vector<std::uint16_t> dims = {25, 512, 512, 512, 512, 512, 512, 512, 9};
  for (std::size_t batch : {1, 2, 3, 5, 6, 7, 8, 13, 16, 31, 32, 33, 64}) {
    expect_network_matches(dims, batch, 1000 + batch, Values::kTypical);
  }
}

TEST_P(KernelExactness, SaturatingValues) {
  for (std::size_t batch : {1, 7, 32}) {
    expect_network_matches({25, 512, 512, 9}, batch, 2000 + batch, Values::kSaturating);
    expect_network_matches({512, 512, 512}, batch, 2100 + batch, Values::kSaturating);
  }
}

TEST_P(KernelExactness, WidthOneEverywhere) {
  expect_network_matches({1, 1, 1, 1, 1, 1, 1, 1, 1}, 5, 3000, Values::kTypical);
  expect_network_matches({1, 1}, 1, 3001, Values::kTypical);
}

TEST_P(KernelExactness, MaximumCapacity) {
  std::vector<std::uint16_t> dims(config::kMaxLayers + 1, config::kMaxWidth);
  expect_network_matches(dims, config::kMaxBatch, 4000, Values::kTypical);
}

TEST_P(KernelExactness, RandomShapes) {
  std::mt19937_64 rng(5000);
  std::uniform_int_distribution<int> layers(1, config::kMaxLayers);
  std::uniform_int_distribution<int> width(1, config::kMaxWidth);
  std::uniform_int_distribution<int> batch(1, config::kMaxBatch);
  for (int trial = 0; trial < 40; ++trial) {
    std::vector<std::uint16_t> dims(layers(rng) + 1);
    for (auto& d : dims) {
      d = static_cast<std::uint16_t>(trial % 2 == 0 ? width(rng) : width(rng) % 80 + 1);
    }
    expect_network_matches(dims, batch(rng), 6000 + trial,
                           trial % 5 == 0 ? Values::kSaturating : Values::kTypical);
  }
}

std::string kernel_name(const ::testing::TestParamInfo<KernelId>& info) {
  std::string name = to_string(info.param);
  std::replace(name.begin(), name.end(), '-', '_');
  return name;
}

INSTANTIATE_TEST_SUITE_P(Kernels, KernelExactness, ::testing::ValuesIn(optimized_kernels()),
                         kernel_name);
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(KernelExactness);

// config::kArenaBytes is the arena the flight binary reserves: the largest network within the
// capacities must fit it on every kernel's layout.
TEST(KernelArena, LargestNetworkFitsTheConfiguredArena) {
  std::vector<std::uint16_t> dims(config::kMaxLayers + 1, config::kMaxWidth);
  const auto model = random_network(dims, 7);
  const ModelView view = model.view();
  for (std::size_t k = 0; k < kKernelCount; ++k) {
    const KernelOps* ops = kernel_ops(static_cast<KernelId>(k));
    if (ops != nullptr) {
      EXPECT_LE(arena_bytes_needed(view, *ops), config::kArenaBytes) << to_string(ops->id);
    }
  }
}

TEST(KernelDispatch, ReferenceIsAlwaysAvailableAndForcible) {
  const KernelOps* ops = nullptr;
  ASSERT_EQ(select_kernel("reference", detect_cpu_features(), &ops), DispatchStatus::kOk);
  EXPECT_EQ(ops->id, KernelId::kReference);
  EXPECT_EQ(select_kernel("no-such-kernel", detect_cpu_features(), &ops),
            DispatchStatus::kUnknownKernel);
}

TEST(KernelDispatch, AutomaticChoiceIsTheFastestAvailable) {
  const CpuFeatures cpu = detect_cpu_features();
  const KernelOps* ops = nullptr;
  ASSERT_EQ(select_kernel(nullptr, cpu, &ops), DispatchStatus::kOk);
  if (kernel_available(KernelId::kAvx512Vnni, cpu)) {
    EXPECT_EQ(ops->id, KernelId::kAvx512Vnni);
  } else if (kernel_available(KernelId::kNeonDot, cpu)) {
    EXPECT_EQ(ops->id, KernelId::kNeonDot);
  }
  CpuFeatures none;
  EXPECT_EQ(select_kernel(nullptr, none, &ops), DispatchStatus::kOk);
  EXPECT_EQ(ops->id, KernelId::kReference);
#if defined(__x86_64__)
  EXPECT_EQ(select_kernel("avx512vnni", none, &ops), DispatchStatus::kCpuUnsupported);
  EXPECT_EQ(select_kernel("neon", cpu, &ops), DispatchStatus::kKernelNotBuilt);
#endif
}

}  // namespace
}  // namespace acas::mlp
