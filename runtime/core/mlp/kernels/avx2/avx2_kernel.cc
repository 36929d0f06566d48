// AVX2 kernel: one packed weight block (16 rows x 4 inputs) is two ymm registers; vpmaddubsw
// forms pair sums of int8 products in int16 and vpmaddwd with ones widens them to int32 row sums.
// Precision::kInt16: a block (16 rows x 2 int16 inputs) is again two ymm registers, and vpmaddwd
// alone forms each row's int32 pair sum. See README.md beside this file for why both are exact and
// how the tiles are chosen.
//
// ISA containment: this file is compiled with the baseline flags. Only the code between
// `#pragma GCC push_options` / `pop_options` below, after every #include but the shared
// driver's (tile_driver.h: templates in an unnamed namespace, no #include), is compiled for AVX2,
// and all of it has internal linkage. So every function this object file emits with external
// (weak/COMDAT) linkage, such as packed::pack_weights or packed::copy_bias, which the linker may
// pick for other callers too, is baseline code.
#include <immintrin.h>

#include <cstring>

#include "runtime/core/mlp/kernel.h"
#include "runtime/core/mlp/kernels/kernel_registry.h"
#include "runtime/core/mlp/kernels/packed_layout.h"
#include "runtime/core/mlp/requantize.h"

namespace acas::mlp {
namespace {

using config::kColBlock;
using config::kColBlock16;
using config::kRowBlock;
using packed::kBlockBytes;
using packed::kBlockElements16;

// --- baseline code ------------------------------------------------------------------------------

// vpmaddubsw multiplies unsigned by signed bytes into saturating int16 pair sums, and a uint8
// input (up to 255) times a weight (up to 127) would saturate a pair. So every input reaches it
// as a signed byte s through the sign trick (|s| unsigned, w negated where s < 0): int8 inputs
// as they are, uint8 inputs as s = x XOR 0x80 = x - 128, whose -128 * sum(w) the prepared bias
// gives back: bias + 128 * rowsum(W[o]).
constexpr std::int32_t kUnsignedInputShift = -128;

void prepare(const LayerView& src, bool signed_inputs, std::int8_t* weights, std::int32_t* bias) {
  packed::pack_weights(src, weights);
  packed::copy_bias(src, signed_inputs ? 0 : -kUnsignedInputShift, bias);
}

std::size_t weight_bytes(std::uint16_t inputs, std::uint16_t outputs) {
  return packed::weight_bytes(inputs, outputs);
}

// Precision::kInt16: vpmaddwd multiplies signed by signed int16, so inputs of either signedness go
// in as they are and the biases need no correction.
std::size_t weight_bytes16(std::uint16_t inputs, std::uint16_t outputs) {
  return packed::weight_bytes16(inputs, outputs);
}

void prepare16(const LayerView& src, std::int16_t* weights, std::int32_t* bias) {
  packed::pack_weights16(src, weights);
  packed::copy_bias16(src, bias);
}

}  // namespace
}  // namespace acas::mlp

// --- AVX2 code: no #include below this line but the shared driver's -----------------------------
// clang has no push_options/target pragmas (the fuzz preset builds with it): the same region
// gets the same target through an attribute applied to every function declared in it.
#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx2"))), apply_to = function)
#else
#pragma GCC push_options
#pragma GCC target("avx2")
#endif

// Templates in an unnamed namespace only (see the header): instantiated here, for AVX2.
#include "runtime/core/mlp/kernels/tile_driver.h"

namespace acas::mlp {
namespace {

// Half a block: 8 rows x 4 inputs, one ymm register.
constexpr std::size_t kHalfBlockBytes = kBlockBytes / 2;

// How a tile reads its inputs. kSigned / kUnsigned: the layer's own rows, from which each group's
// signed bytes s (x itself, or x XOR 0x80 = x - 128; prepare added 128 * rowsum to the bias) and
// |s| are made after the broadcast. kSplit (batch 1): a row of s and, x_stride bytes after it, a
// row of |s|, made once per layer by split_input(), so the stream loop only broadcasts them.
enum class Input { kSigned, kUnsigned, kSplit };

// Four input bytes, replicated to all 8 lanes, as the signed bytes s and their magnitudes |s|.
template <Input kInput>
inline void broadcast_input(const std::uint8_t* x, std::size_t x_stride, __m256i& s,
                            __m256i& s_abs) {
  std::int32_t four = 0;
  std::memcpy(&four, x, sizeof(four));
  s = _mm256_set1_epi32(four);
  if constexpr (kInput == Input::kSplit) {
    std::memcpy(&four, x + x_stride, sizeof(four));
    s_abs = _mm256_set1_epi32(four);
  } else {
    if constexpr (kInput == Input::kUnsigned) {
      s = _mm256_xor_si256(s, _mm256_set1_epi8(-128));
    }
    s_abs = _mm256_abs_epi8(s);
  }
}

// One input row -> the rows of s and |s| that Input::kSplit reads, over the bytes a tile reads.
inline void split_input(const std::uint8_t* x, std::size_t bytes, bool signed_inputs,
                        std::uint8_t* s, std::uint8_t* s_abs) {
  const __m256i flip = signed_inputs ? _mm256_setzero_si256() : _mm256_set1_epi8(-128);
  std::size_t i = 0;
  for (; i + 32 <= bytes; i += 32) {
    const __m256i v =
        _mm256_xor_si256(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(x + i)), flip);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(s + i), v);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(s_abs + i), _mm256_abs_epi8(v));
  }
  for (; i < bytes; ++i) {
    const auto v = static_cast<std::int8_t>(signed_inputs ? x[i] : x[i] ^ 0x80U);
    s[i] = static_cast<std::uint8_t>(v);
    s_abs[i] = static_cast<std::uint8_t>(v < 0 ? -v : v);  // |-128| = 128 as uint8
  }
}

// acc += p. The intrinsic is equivalent, but with the sign trick's extra registers GCC 12 then
// keeps copies of several accumulators on the stack and stores them in every iteration of a
// 2 x 2 tile; the asm with a read-write operand keeps each one in its register.
inline void accumulate(__m256i& acc, __m256i p) {
  asm("vpaddd %1, %0, %0" : "+x"(acc) : "x"(p));
}

inline __m256i products(__m256i s, __m256i s_abs, __m256i w, __m256i ones) {
  return _mm256_madd_epi16(_mm256_maddubs_epi16(s_abs, _mm256_sign_epi8(w, s)), ones);
}

// Per-row requantization constants of one half block (8 rows), split into even and odd int32
// lanes because the exact 32x32->64 multiply (vpmuludq) only reads the even lane of each pair.
struct Requant {
  __m256i mult_even, mult_odd, shift_even, shift_odd, round_even, round_odd;
};

inline Requant load_requant(const std::int32_t* multiplier, const std::int32_t* shift) {
  const __m256i mult = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(multiplier));
  const __m256i sh = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(shift));
  const __m256i one = _mm256_set1_epi64x(1);
  Requant q{};
  q.mult_even = mult;
  q.mult_odd = _mm256_srli_epi64(mult, 32);
  q.shift_even = _mm256_and_si256(sh, _mm256_set1_epi64x(0xFFFFFFFF));
  q.shift_odd = _mm256_srli_epi64(sh, 32);
  q.round_even = _mm256_sllv_epi64(one, _mm256_sub_epi64(q.shift_even, one));
  q.round_odd = _mm256_sllv_epi64(one, _mm256_sub_epi64(q.shift_odd, one));
  return q;
}

// min(v, kLimit) on 64-bit lanes. Values here are below 2^63, so the signed 64-bit compare (the
// only one AVX2 has) is the unsigned one.
template <std::int32_t kLimit>
inline __m256i min_epi64(__m256i v) {
  const __m256i limit = _mm256_set1_epi64x(kLimit);
  return _mm256_blendv_epi8(v, limit, _mm256_cmpgt_epi64(v, limit));
}

// requantize_relu() (kLimit = kMaxActivation) or requantize_relu16() (kMaxActivation16) on 8
// lanes, as int32 in [0, kLimit]. Clamping at 0 first makes the ReLU and lets the product be
// unsigned. The 64-bit lanes cannot overflow: kInt8 has acc < 2^25, kInt16 acc < 2^31 (the engine
// checked row_accumulator_bound), multiplier < 2^31, so product < 2^62 and product + round (at
// most 2^61) < 2^63; hence the logical right shift equals the scalar arithmetic one.
template <std::int32_t kLimit>
inline __m256i requantize8(__m256i acc, const Requant& q) {
  const __m256i a = _mm256_max_epi32(acc, _mm256_setzero_si256());
  __m256i even = _mm256_mul_epu32(a, q.mult_even);
  __m256i odd = _mm256_mul_epu32(_mm256_srli_epi64(a, 32), q.mult_odd);
  even = min_epi64<kLimit>(_mm256_srlv_epi64(_mm256_add_epi64(even, q.round_even), q.shift_even));
  odd = min_epi64<kLimit>(_mm256_srlv_epi64(_mm256_add_epi64(odd, q.round_odd), q.shift_odd));
  return _mm256_or_si256(even, _mm256_slli_epi64(odd, 32));
}

// Two halves of 8 int32 in [0, 255] -> 16 bytes in row order (neither pack saturates: vpackssdw
// keeps [0, 255] in int16, vpackuswb in uint8). vpackssdw interleaves 128-bit lanes, which the
// 64-bit permute undoes before the final pack.
inline __m128i narrow16(__m256i low, __m256i high) {
  const __m256i words = _mm256_permute4x64_epi64(_mm256_packs_epi32(low, high), 0xD8);
  return _mm_packus_epi16(_mm256_castsi256_si128(words), _mm256_extracti128_si256(words, 1));
}

// The micro-tile for tile_driver.h, one per way of reading the inputs.
// RB row blocks x NB batch rows; 2 * RB * NB * S accumulators must fit the 16 ymm registers with
// the ones and XOR constants, a broadcast s, |s| and a temporary.
template <Input kInput>
struct Tiles {
  template <typename Out, int RB, int NB>
  static void tile(const PreparedLayer& layer, std::size_t rb, const std::uint8_t* x,
                   std::size_t x_stride, Out* out, std::size_t out_stride);
};

template <Input kInput>
template <typename Out, int RB, int NB>
void Tiles<kInput>::tile(const PreparedLayer& layer, std::size_t rb, const std::uint8_t* x,
                         std::size_t x_stride, Out* out, std::size_t out_stride) {
  constexpr int S = tile_driver::group_split(2 * RB * NB);
  static_assert(RB <= 8 && NB <= 8 && 2 * RB * NB * S + 5 <= 16,
                "a tile's accumulators, 2 constants, s, |s| and a product must fit 16 ymm");
  const std::size_t n_groups = packed::groups(layer.inputs);
  const std::size_t block_stride = n_groups * kBlockBytes;
  const std::int8_t* w = layer.weights + rb * block_stride;
  const __m256i ones = _mm256_set1_epi16(1);

  __m256i acc[S][RB][NB][2];
#pragma GCC unroll 4
  for (int s = 0; s < S; ++s) {
#pragma GCC unroll 8
    for (int r = 0; r < RB; ++r) {
#pragma GCC unroll 8
      for (int b = 0; b < NB; ++b) {
        acc[s][r][b][0] = _mm256_setzero_si256();
        acc[s][r][b][1] = _mm256_setzero_si256();
      }
    }
  }

  auto step = [&](int s, std::size_t g) __attribute__((always_inline)) {
#pragma GCC unroll 8
    for (int b = 0; b < NB; ++b) {
      __m256i xb;
      __m256i x_abs;
      broadcast_input<kInput>(x + b * x_stride + g * kColBlock, x_stride, xb, x_abs);
#pragma GCC unroll 8
      for (int r = 0; r < RB; ++r) {
        const std::int8_t* block = w + r * block_stride + g * kBlockBytes;
#pragma GCC unroll 2
        for (int h = 0; h < 2; ++h) {
          const __m256i wv =
              _mm256_loadu_si256(reinterpret_cast<const __m256i*>(block + h * kHalfBlockBytes));
          accumulate(acc[s][r][b][h], products(xb, x_abs, wv, ones));
        }
      }
    }
  };

  std::size_t g = 0;
  for (; g + S <= n_groups; g += S) {
#pragma GCC unroll 4
    for (int s = 0; s < S; ++s) {
      step(s, g + s);
    }
  }
  for (; g < n_groups; ++g) {
    step(0, g);
  }

#pragma GCC unroll 8
  for (int r = 0; r < RB; ++r) {
    const std::size_t row = (rb + r) * kRowBlock;
    __m256i bias[2];
    bias[0] = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(layer.bias + row));
    bias[1] = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(layer.bias + row + 8));
#pragma GCC unroll 8
    for (int b = 0; b < NB; ++b) {
      __m256i sum[2] = {bias[0], bias[1]};
#pragma GCC unroll 4
      for (int s = 0; s < S; ++s) {
        sum[0] = _mm256_add_epi32(sum[0], acc[s][r][b][0]);
        sum[1] = _mm256_add_epi32(sum[1], acc[s][r][b][1]);
      }
      Out* dst = out + b * out_stride + row;
      if constexpr (sizeof(Out) == 1) {
        const __m256i low = requantize8<kMaxActivation>(
            sum[0], load_requant(layer.multiplier + row, layer.shift + row));
        const __m256i high = requantize8<kMaxActivation>(
            sum[1], load_requant(layer.multiplier + row + 8, layer.shift + row + 8));
        _mm_storeu_si128(reinterpret_cast<__m128i*>(dst), narrow16(low, high));
      } else {
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(dst), sum[0]);
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(dst + 8), sum[1]);
      }
    }
  }
}

// --- Precision::kInt16 ---------------------------------------------------------------------------

// Half a kInt16 block: 8 rows x 2 int16 inputs, one ymm register (rows 0-7, then rows 8-15).
constexpr std::size_t kHalfBlockElements16 = kBlockElements16 / 2;

// The two int16 inputs of a group as one 32-bit value, replicated to all 8 lanes: each lane then
// holds the same (x[2g], x[2g+1]) pair that the lane's row of weights (w[2g], w[2g+1]) pairs with.
inline __m256i broadcast_pair(const std::int16_t* x) {
  std::int32_t pair = 0;
  std::memcpy(&pair, x, sizeof(pair));
  return _mm256_set1_epi32(pair);
}

// Two halves of 8 int32 in [0, 32767] -> 16 int16 in row order (vpackssdw does not saturate
// them). vpackssdw interleaves 128-bit lanes, which the 64-bit permute undoes.
inline __m256i narrow16_words(__m256i low, __m256i high) {
  return _mm256_permute4x64_epi64(_mm256_packs_epi32(low, high), 0xD8);
}

// The kInt16 micro-tile for tile_driver.h: RB row blocks x NB batch rows. Per group and batch row
// one broadcast; per half block and batch row one vpmaddwd into a temporary and one vpaddd. No
// sign trick, offset or widening step: 2 * RB * NB * S accumulators, a broadcast and a product
// must fit the 16 ymm registers, and the weights of the group go into the registers left (else
// vpmaddwd reads them from L1 as its memory operand).
struct Tiles16 {
  template <typename Out, int RB, int NB>
  static void tile(const PreparedLayer& layer, std::size_t rb, const std::int16_t* x,
                   std::size_t x_stride, Out* out, std::size_t out_stride);
};

template <typename Out, int RB, int NB>
void Tiles16::tile(const PreparedLayer& layer, std::size_t rb, const std::int16_t* x,
                   std::size_t x_stride, Out* out, std::size_t out_stride) {
  constexpr int S = tile_driver::group_split(2 * RB * NB);
  static_assert(RB <= 8 && NB <= 8 && 2 * RB * NB * S + 2 <= 16,
                "a tile's accumulators, a broadcast and a product must fit 16 ymm");
  const std::size_t n_groups = packed::groups16(layer.inputs);
  const std::size_t block_stride = n_groups * kBlockElements16;  // one row block to the next
  const std::int16_t* w = layer.weights16 + rb * block_stride;

  __m256i acc[S][RB][NB][2];
#pragma GCC unroll 4
  for (int s = 0; s < S; ++s) {
#pragma GCC unroll 8
    for (int r = 0; r < RB; ++r) {
#pragma GCC unroll 8
      for (int b = 0; b < NB; ++b) {
        acc[s][r][b][0] = _mm256_setzero_si256();
        acc[s][r][b][1] = _mm256_setzero_si256();
      }
    }
  }

  // vpmaddwd: per int32 lane w[2g] * x[2g] + w[2g+1] * x[2g+1], exact: its one overflow case
  // (both products (-32768)^2) cannot occur, weights and inputs are never -32768, so a pair is at
  // most 2 * 32767^2 < 2^31. Every running sum (and, below, bias + their sum) is a partial sum of
  // the row, so |sum| <= row_accumulator_bound <= 2^31 - 1 (checked by the engine): vpaddd never
  // wraps, whatever the order of the additions.
  auto step = [&](int s, std::size_t g) __attribute__((always_inline)) {
#pragma GCC unroll 8
    for (int b = 0; b < NB; ++b) {
      const __m256i xb = broadcast_pair(x + b * x_stride + g * kColBlock16);
#pragma GCC unroll 8
      for (int r = 0; r < RB; ++r) {
        const std::int16_t* block = w + r * block_stride + g * kBlockElements16;
#pragma GCC unroll 2
        for (int h = 0; h < 2; ++h) {
          const __m256i wv = _mm256_loadu_si256(
              reinterpret_cast<const __m256i*>(block + h * kHalfBlockElements16));
          accumulate(acc[s][r][b][h], _mm256_madd_epi16(wv, xb));
        }
      }
    }
  };

  std::size_t g = 0;
  for (; g + S <= n_groups; g += S) {
#pragma GCC unroll 4
    for (int s = 0; s < S; ++s) {
      step(s, g + s);
    }
  }
  for (; g < n_groups; ++g) {
    step(0, g);
  }

#pragma GCC unroll 8
  for (int r = 0; r < RB; ++r) {
    const std::size_t row = (rb + r) * kRowBlock;
    __m256i bias[2];
    bias[0] = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(layer.bias + row));
    bias[1] = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(layer.bias + row + 8));
    Requant q[2]{};
    if constexpr (sizeof(Out) == 2) {
      q[0] = load_requant(layer.multiplier + row, layer.shift + row);
      q[1] = load_requant(layer.multiplier + row + 8, layer.shift + row + 8);
    }
#pragma GCC unroll 8
    for (int b = 0; b < NB; ++b) {
      __m256i sum[2] = {bias[0], bias[1]};
#pragma GCC unroll 4
      for (int s = 0; s < S; ++s) {
        sum[0] = _mm256_add_epi32(sum[0], acc[s][r][b][0]);
        sum[1] = _mm256_add_epi32(sum[1], acc[s][r][b][1]);
      }
      Out* dst = out + b * out_stride + row;
      if constexpr (sizeof(Out) == 2) {  // hidden layer: int16 activations in [0, 32767]
        const __m256i low = requantize8<kMaxActivation16>(sum[0], q[0]);
        const __m256i high = requantize8<kMaxActivation16>(sum[1], q[1]);
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(dst), narrow16_words(low, high));
      } else {  // output layer: the int32 accumulators
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(dst), sum[0]);
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(dst + 8), sum[1]);
      }
    }
  }
}

// Batch 1 walks the weights in memory order (one row block, g split 4 ways = 8 accumulator
// chains), a single sequential stream. Larger batches: 2 row blocks x 2 rows = 8 accumulators,
// each weight load used twice (2 x 3 and larger tiles spill under GCC 12).
constexpr int kRowBlocksBatch1 = 1;
constexpr int kRowBlocksTile = 2;
constexpr int kBatchTile = 2;

// kInt16, batch 1: the same single stream (one row block, g split 4 ways = 8 accumulator chains).
// Larger batches: 1 row block x 4 rows = 8 accumulators; the block's two weight registers are
// loaded once per group and used 4 times, and the row block's weights (16 KiB at 512 inputs) stay
// in L1 across all the batch tiles. Measured at 512 x 512, batch 32 and 64 (GCC 12, 2-core EPYC
// VM, noisy): 1 x 4 was the fastest or within noise of it; 1 x 5, 1 x 6, 2 x 3 close behind,
// 2 x 2, 3 x 2 and 1 x 7 (which runs out of registers for the weights) 20-40 % slower.
constexpr int kRowBlocksTile16 = 1;
constexpr int kBatchTile16 = 4;

struct Avx2 {
  template <typename Out>
  static void run(const PreparedLayer& layer, const std::uint8_t* x, std::size_t x_stride,
                  std::size_t batch, Out* out, std::size_t out_stride) {
    if (batch == 1) {
      constexpr std::size_t kRow = config::round_up(config::kMaxWidth, kColBlock);
      alignas(32) std::uint8_t split[2 * kRow];
      split_input(x, packed::groups(layer.inputs) * kColBlock, layer.signed_inputs, split,
                  split + kRow);
      tile_driver::sweep<Tiles<Input::kSplit>, Out, kRowBlocksBatch1, 1>(layer, split, kRow, batch,
                                                                         out, out_stride);
    } else if (layer.signed_inputs) {
      tile_driver::sweep<Tiles<Input::kSigned>, Out, kRowBlocksTile, kBatchTile>(
          layer, x, x_stride, batch, out, out_stride);
    } else {
      tile_driver::sweep<Tiles<Input::kUnsigned>, Out, kRowBlocksTile, kBatchTile>(
          layer, x, x_stride, batch, out, out_stride);
    }
  }

  // Precision::kInt16: one tile for both input signednesses (vpmaddwd is signed x signed).
  template <typename Out>
  static void run16(const PreparedLayer& layer, const std::int16_t* x, std::size_t x_stride,
                    std::size_t batch, Out* out, std::size_t out_stride) {
    if (batch == 1) {
      tile_driver::sweep<Tiles16, Out, kRowBlocksBatch1, 1>(layer, x, x_stride, batch, out,
                                                            out_stride);
    } else {
      tile_driver::sweep<Tiles16, Out, kRowBlocksTile16, kBatchTile16>(layer, x, x_stride, batch,
                                                                       out, out_stride);
    }
  }
};

#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif
// --- end of AVX2 code ----------------------------------------------------------------------------

}  // namespace

const KernelOps kAvx2Kernel{KernelId::kAvx2,
                            weight_bytes,
                            prepare,
                            tile_driver::hidden_layer<Avx2>,
                            tile_driver::output_layer<Avx2>,
                            weight_bytes16,
                            prepare16,
                            tile_driver::hidden_layer16<Avx2>,
                            tile_driver::output_layer16<Avx2>};

}  // namespace acas::mlp
