// AVX2 kernel: one packed weight block (16 rows x 4 inputs) is two ymm registers; vpmaddubsw
// forms pair sums of int8 products in int16 and vpmaddwd with ones widens them to int32 row sums.
// See README.md beside this file for why that is exact and how the tiles are chosen.
#include <immintrin.h>

#include <cstring>

#include "runtime/core/mlp/kernel.h"
#include "runtime/core/mlp/kernels/kernel_registry.h"
#include "runtime/core/mlp/kernels/packed_layout.h"

namespace acas::mlp {
namespace {

using config::kColBlock;
using config::kRowBlock;
using packed::kBlockBytes;

// Half a block: 8 rows x 4 inputs, one ymm register.
constexpr std::size_t kHalfBlockBytes = kBlockBytes / 2;

void prepare(const LayerView& src, bool /*signed_inputs*/, std::int8_t* weights, std::int32_t* bias) {
  packed::pack_weights(src, weights);
  packed::copy_bias(src, 0, bias);
}

inline __m256i broadcast_input(const std::int8_t* x) {
  std::int32_t four = 0;
  std::memcpy(&four, x, sizeof(four));
  return _mm256_set1_epi32(four);
}

// vpmaddubsw saturates its int16 pair sums, but |x|, |w| <= 127 bound a pair by 2 * 127 * 127 =
// 32258 < 32767, so it never does. Its first operand is unsigned: nonnegative inputs go in as they
// are; signed ones go in as |x| with the weight's sign flipped where x < 0 (vpsignb), which gives
// the same products (x = 0 zeroes the weight, also right). Weights are never -128, so negating
// one cannot overflow.
template <bool kSigned>
inline __m256i products(__m256i xb, __m256i x_abs, __m256i w, __m256i ones) {
  const __m256i pairs = kSigned ? _mm256_maddubs_epi16(x_abs, _mm256_sign_epi8(w, xb))
                                : _mm256_maddubs_epi16(xb, w);
  return _mm256_madd_epi16(pairs, ones);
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
  Requant q;
  q.mult_even = mult;
  q.mult_odd = _mm256_srli_epi64(mult, 32);
  q.shift_even = _mm256_and_si256(sh, _mm256_set1_epi64x(0xFFFFFFFF));
  q.shift_odd = _mm256_srli_epi64(sh, 32);
  q.round_even = _mm256_sllv_epi64(one, _mm256_sub_epi64(q.shift_even, one));
  q.round_odd = _mm256_sllv_epi64(one, _mm256_sub_epi64(q.shift_odd, one));
  return q;
}

// Values here are below 2^61, so the signed 64-bit compare is the unsigned one.
inline __m256i min127_epi64(__m256i v) {
  const __m256i limit = _mm256_set1_epi64x(127);
  return _mm256_blendv_epi8(v, limit, _mm256_cmpgt_epi64(v, limit));
}

// requantize_relu() on 8 lanes, as int32 in [0, 127]. Clamping at 0 first makes the ReLU and
// lets the product be unsigned; acc < 2^25 and multiplier < 2^31 keep product + round below
// 2^62, so the logical right shift equals the scalar arithmetic one.
inline __m256i requantize8(__m256i acc, const Requant& q) {
  const __m256i a = _mm256_max_epi32(acc, _mm256_setzero_si256());
  __m256i even = _mm256_mul_epu32(a, q.mult_even);
  __m256i odd = _mm256_mul_epu32(_mm256_srli_epi64(a, 32), q.mult_odd);
  even = min127_epi64(_mm256_srlv_epi64(_mm256_add_epi64(even, q.round_even), q.shift_even));
  odd = min127_epi64(_mm256_srlv_epi64(_mm256_add_epi64(odd, q.round_odd), q.shift_odd));
  return _mm256_or_si256(even, _mm256_slli_epi64(odd, 32));
}

// Two halves of 8 int32 in [0, 127] -> 16 bytes in row order. vpackssdw interleaves 128-bit
// lanes, which the 64-bit permute undoes before the final pack.
inline __m128i narrow16(__m256i low, __m256i high) {
  const __m256i words = _mm256_permute4x64_epi64(_mm256_packs_epi32(low, high), 0xD8);
  return _mm_packus_epi16(_mm256_castsi256_si128(words), _mm256_extracti128_si256(words, 1));
}

// Independent accumulator chains: split the g loop when the tile alone has too few.
constexpr int split_for(int chains) { return chains >= 8 ? 1 : (chains >= 4 ? 2 : 4); }

// RB row blocks x NB batch rows; 2 * RB * NB * S accumulators must fit the 16 ymm registers with
// the ones vector, a broadcast and a temporary.
template <bool kSigned, typename Out, int RB, int NB>
void tile(const PreparedLayer& layer, std::size_t rb, const std::int8_t* x, std::size_t x_stride,
          Out* out, std::size_t out_stride) {
  constexpr int S = split_for(2 * RB * NB);
  static_assert(RB <= 8 && NB <= 8 && 2 * RB * NB * S + 3 <= 16,
                "a tile's accumulators, ones, broadcast and product must fit 16 ymm");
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
      const __m256i xb = broadcast_input(x + b * x_stride + g * kColBlock);
      const __m256i x_abs = kSigned ? _mm256_abs_epi8(xb) : xb;
#pragma GCC unroll 8
      for (int r = 0; r < RB; ++r) {
        const std::int8_t* block = w + r * block_stride + g * kBlockBytes;
#pragma GCC unroll 2
        for (int h = 0; h < 2; ++h) {
          const __m256i wv =
              _mm256_loadu_si256(reinterpret_cast<const __m256i*>(block + h * kHalfBlockBytes));
          acc[s][r][b][h] =
              _mm256_add_epi32(acc[s][r][b][h], products<kSigned>(xb, x_abs, wv, ones));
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
        const __m256i low = requantize8(sum[0], load_requant(layer.multiplier + row,
                                                             layer.shift + row));
        const __m256i high = requantize8(sum[1], load_requant(layer.multiplier + row + 8,
                                                              layer.shift + row + 8));
        _mm_storeu_si128(reinterpret_cast<__m128i*>(dst), narrow16(low, high));
      } else {
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(dst), sum[0]);
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(dst + 8), sum[1]);
      }
    }
  }
}

template <bool kSigned, typename Out, int RB, int K>
void tile_remainder(std::size_t rows, const PreparedLayer& layer, std::size_t rb,
                    const std::int8_t* x, std::size_t x_stride, Out* out, std::size_t out_stride) {
  if constexpr (K > 0) {
    if (rows == K) {
      tile<kSigned, Out, RB, K>(layer, rb, x, x_stride, out, out_stride);
    } else {
      tile_remainder<kSigned, Out, RB, K - 1>(rows, layer, rb, x, x_stride, out, out_stride);
    }
  }
}

// Row blocks outer, so the RB row blocks' weights stay in L1 while every batch tile uses them.
template <bool kSigned, typename Out, int RB, int NB>
void batch_sweep(const PreparedLayer& layer, std::size_t rb, const std::int8_t* x,
                 std::size_t x_stride, std::size_t batch, Out* out, std::size_t out_stride) {
  std::size_t b = 0;
  for (; b + NB <= batch; b += NB) {
    tile<kSigned, Out, RB, NB>(layer, rb, x + b * x_stride, x_stride, out + b * out_stride,
                               out_stride);
  }
  tile_remainder<kSigned, Out, RB, NB - 1>(batch - b, layer, rb, x + b * x_stride, x_stride,
                                           out + b * out_stride, out_stride);
}

template <bool kSigned, typename Out, int RB, int NB>
void sweep(const PreparedLayer& layer, const std::int8_t* x, std::size_t x_stride,
           std::size_t batch, Out* out, std::size_t out_stride) {
  const std::size_t n_rb = packed::row_blocks(layer.outputs);
  std::size_t rb = 0;
  for (; rb + RB <= n_rb; rb += RB) {
    batch_sweep<kSigned, Out, RB, NB>(layer, rb, x, x_stride, batch, out, out_stride);
  }
  for (; rb < n_rb; ++rb) {
    batch_sweep<kSigned, Out, 1, NB>(layer, rb, x, x_stride, batch, out, out_stride);
  }
}

// Batch 1 walks the weights in memory order (one row block, g split 4 ways = 8 accumulator
// chains), a single sequential stream. Larger batches: 2 row blocks x 2 rows = 8 accumulators,
// each weight load used twice (2 x 3 and larger tiles spill under GCC 12).
constexpr int kRowBlocksBatch1 = 1;
constexpr int kRowBlocksTile = 2;
constexpr int kBatchTile = 2;

template <bool kSigned, typename Out>
void run_signed(const PreparedLayer& layer, const std::int8_t* x, std::size_t x_stride,
                std::size_t batch, Out* out, std::size_t out_stride) {
  if (batch == 1) {
    sweep<kSigned, Out, kRowBlocksBatch1, 1>(layer, x, x_stride, batch, out, out_stride);
  } else {
    sweep<kSigned, Out, kRowBlocksTile, kBatchTile>(layer, x, x_stride, batch, out, out_stride);
  }
}

template <typename Out>
void run(const PreparedLayer& layer, const std::int8_t* x, std::size_t x_stride,
         std::size_t batch, Out* out, std::size_t out_stride) {
  if (layer.signed_inputs) {
    run_signed<true, Out>(layer, x, x_stride, batch, out, out_stride);
  } else {
    run_signed<false, Out>(layer, x, x_stride, batch, out, out_stride);
  }
}

// TRANSITION to the uint8-activation contract: signatures only, arithmetic still int8 [0, 127].
void hidden_layer(const PreparedLayer& layer, const std::uint8_t* x, std::size_t x_stride,
                  std::size_t batch, std::uint8_t* y, std::size_t y_stride) {
  run<std::int8_t>(layer, reinterpret_cast<const std::int8_t*>(x), x_stride, batch,
                   reinterpret_cast<std::int8_t*>(y), y_stride);
}

void output_layer(const PreparedLayer& layer, const std::uint8_t* x, std::size_t x_stride,
                  std::size_t batch, std::int32_t* acc, std::size_t acc_stride) {
  run<std::int32_t>(layer, reinterpret_cast<const std::int8_t*>(x), x_stride, batch, acc,
                    acc_stride);
}

}  // namespace

const KernelOps kAvx2Kernel{KernelId::kAvx2, packed::weight_bytes, prepare, hidden_layer,
                            output_layer};

}  // namespace acas::mlp
