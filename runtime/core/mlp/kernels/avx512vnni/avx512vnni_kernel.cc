// AVX-512 VNNI kernel: one packed weight block (16 rows x 4 inputs) is one zmm register, and one
// vpdpbusd adds its 64 products into 16 int32 row sums. See README.md beside this file for the
// layout, how each input signedness reaches vpdpbusd and why the result is bit-exact with the
// reference kernel.
//
// ISA containment: this file is compiled with the baseline flags. Only the code between
// `#pragma GCC push_options` / `pop_options` below, after every #include but the shared
// driver's (tile_driver.h: templates in an unnamed namespace, no #include), is compiled for
// AVX-512, and all of it has internal linkage. So every function this object file emits with
// external (weak/COMDAT) linkage, such as packed::pack_weights or packed::copy_bias, which the
// linker may pick for other callers too, is baseline code.

// GCC 12's AVX-512 headers trip its own -Wuninitialized once inlined (GCC bug 105593, fixed in
// GCC 13): their _mm512_undefined_* helpers self-initialise on purpose. Silenced for them only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#if !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // GCC only
#endif
#include <immintrin.h>
#pragma GCC diagnostic pop

#include <cstring>

#include "runtime/core/mlp/kernel.h"
#include "runtime/core/mlp/kernels/kernel_registry.h"
#include "runtime/core/mlp/kernels/packed_layout.h"
#include "runtime/core/mlp/requantize.h"

namespace acas::mlp {
namespace {

using config::kColBlock;
using config::kRowBlock;
using packed::kBlockBytes;

// --- baseline code ------------------------------------------------------------------------------

// vpdpbusd multiplies unsigned by signed bytes. Hidden-layer inputs are uint8 already and go in as
// they are. First-layer inputs are int8, so the kernel feeds x + 128 (x XOR 0x80, in [1, 255]) and
// the prepared bias absorbs it: bias - 128 * rowsum(W[o]). Every intermediate stays inside int32
// (|bias| <= 2^24, 128 * rowsum <= 2^23, sum of products <= 255 * 127 * 512 < 2^24), and
// wrap-around addition is exact anyway, so the final sum equals the reference's.
constexpr std::int32_t kSignedInputShift = 128;

void prepare(const LayerView& src, bool signed_inputs, std::int8_t* weights, std::int32_t* bias) {
  packed::pack_weights(src, weights);
  packed::copy_bias(src, signed_inputs ? -kSignedInputShift : 0, bias);
}

std::size_t weight_bytes(std::uint16_t inputs, std::uint16_t outputs) {
  return packed::weight_bytes(inputs, outputs);
}

// Precision::kInt16: vpdpwssd multiplies signed int16 pairs, so both input signednesses go in as
// they are and the bias needs no correction.
void prepare16(const LayerView& src, std::int16_t* weights, std::int32_t* bias) {
  packed::pack_weights16(src, weights);
  packed::copy_bias16(src, bias);
}

std::size_t weight_bytes16(std::uint16_t inputs, std::uint16_t outputs) {
  return packed::weight_bytes16(inputs, outputs);
}

}  // namespace
}  // namespace acas::mlp

// --- AVX-512 code: no #include below this line but the shared driver's --------------------------
// clang has no push_options/target pragmas (the fuzz preset builds with it): the same region
// gets the same target through an attribute applied to every function declared in it.
#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx512f,avx512bw,avx512vl,avx512vnni"))), \
                             apply_to = function)
#else
#pragma GCC push_options
#pragma GCC target("avx512f,avx512bw,avx512vl,avx512vnni")
#endif

// Templates in an unnamed namespace only (see the header): instantiated here, for AVX-512.
#include "runtime/core/mlp/kernels/tile_driver.h"

namespace acas::mlp {
namespace {

// Four input bytes, replicated to all 16 lanes, as vpdpbusd's unsigned operand: uint8 inputs as
// they are, int8 inputs shifted by +128 (prepare folded -128 * rowsum into the bias).
template <bool kSigned>
inline __m512i broadcast_input(const std::uint8_t* x) {
  std::int32_t four = 0;
  std::memcpy(&four, x, sizeof(four));
  const __m512i xb = _mm512_set1_epi32(four);
  return kSigned ? _mm512_xor_si512(xb, _mm512_set1_epi8(-128)) : xb;
}

// acc += the four u8 x s8 products of each lane. The intrinsic is equivalent, but GCC 12 then fails
// to keep a 4 x 6 tile's accumulators tied to their registers and spills all 24 of them in every
// iteration; the asm with a read-write operand keeps each one in place (clang needs neither).
inline void dpbusd(__m512i& acc, __m512i u8, __m512i s8) {
  asm("vpdpbusd %2, %1, %0" : "+v"(acc) : "v"(u8), "v"(s8));
}

// Per-row requantization constants of one row block, split into the even and odd int32 lanes
// because the exact 32x32->64 multiply (vpmuludq) only reads the even lane of each 64-bit pair.
struct Requant {
  __m512i mult_even, mult_odd, shift_even, shift_odd, round_even, round_odd;
};

inline Requant load_requant(const PreparedLayer& layer, std::size_t rb) {
  const __m512i mult = _mm512_loadu_si512(layer.multiplier + rb * kRowBlock);
  const __m512i shift = _mm512_loadu_si512(layer.shift + rb * kRowBlock);
  const __m512i low32 = _mm512_set1_epi64(0xFFFFFFFF);
  const __m512i one = _mm512_set1_epi64(1);
  Requant q{};
  q.mult_even = mult;
  q.mult_odd = _mm512_srli_epi64(mult, 32);
  q.shift_even = _mm512_and_si512(shift, low32);
  q.shift_odd = _mm512_srli_epi64(shift, 32);
  q.round_even = _mm512_sllv_epi64(one, _mm512_sub_epi64(q.shift_even, one));
  q.round_odd = _mm512_sllv_epi64(one, _mm512_sub_epi64(q.shift_odd, one));
  return q;
}

// requantize_relu() on 16 lanes, as uint8 in [0, 255]. Clamping at 0 first makes the ReLU and
// lets the product be unsigned; acc < 2^25 and multiplier < 2^31 keep product + round below 2^62,
// so the 64-bit lanes never overflow and the logical right shift equals the scalar arithmetic
// one. After min(., 255) in 64 bits every lane fits a byte, so vpmovdb's truncation is exact.
// kInt16 (requantize_relu16): acc < 2^31 and multiplier < 2^31 keep product + round below 2^63,
// so the same unsigned 64-bit lanes are exact; the result is saturated at kLimit before narrowing.
template <std::int32_t kLimit>
inline __m512i requantize_lanes(__m512i acc, const Requant& q) {
  const __m512i a = _mm512_max_epi32(acc, _mm512_setzero_si512());
  const __m512i limit = _mm512_set1_epi64(kLimit);
  __m512i even = _mm512_mul_epu32(a, q.mult_even);
  __m512i odd = _mm512_mul_epu32(_mm512_srli_epi64(a, 32), q.mult_odd);
  even = _mm512_srlv_epi64(_mm512_add_epi64(even, q.round_even), q.shift_even);
  odd = _mm512_srlv_epi64(_mm512_add_epi64(odd, q.round_odd), q.shift_odd);
  even = _mm512_min_epu64(even, limit);
  odd = _mm512_min_epu64(odd, limit);
  return _mm512_or_si512(even, _mm512_slli_epi64(odd, 32));
}

inline __m128i requantize16(__m512i acc, const Requant& q) {
  return _mm512_cvtepi32_epi8(requantize_lanes<kMaxActivation>(acc, q));
}

inline __m256i requantize16_int16(__m512i acc, const Requant& q) {
  return _mm512_cvtepi32_epi16(requantize_lanes<kMaxActivation16>(acc, q));
}

// The micro-tile for tile_driver.h, one per input signedness.
// RB row blocks x NB batch rows: each weight register is reused NB times, each broadcast input
// RB times, and all RB * NB * S accumulators stay in the 32 zmm registers.
template <bool kSigned>
struct Tiles {
  template <typename Out, int RB, int NB>
  static void tile(const PreparedLayer& layer, std::size_t rb, const std::uint8_t* x,
                   std::size_t x_stride, Out* out, std::size_t out_stride);
};

template <bool kSigned>
template <typename Out, int RB, int NB>
void Tiles<kSigned>::tile(const PreparedLayer& layer, std::size_t rb, const std::uint8_t* x,
                          std::size_t x_stride, Out* out, std::size_t out_stride) {
  constexpr int S = tile_driver::group_split(RB * NB);
  static_assert(RB <= 8 && NB <= 8 && RB * NB * S + RB + 2 <= 32,
                "a tile's accumulators, weights, broadcast and XOR constant must fit 32 zmm");
  const std::size_t n_groups = packed::groups(layer.inputs);
  const std::size_t block_stride = n_groups * kBlockBytes;  // one row block to the next
  const std::int8_t* w = layer.weights + rb * block_stride;

  __m512i acc[S][RB][NB];
#pragma GCC unroll 4
  for (int s = 0; s < S; ++s) {
#pragma GCC unroll 8
    for (int r = 0; r < RB; ++r) {
#pragma GCC unroll 8
      for (int b = 0; b < NB; ++b) {
        acc[s][r][b] = _mm512_setzero_si512();
      }
    }
  }

  auto step = [&](int s, std::size_t g) __attribute__((always_inline)) {
    __m512i wv[RB];
#pragma GCC unroll 8
    for (int r = 0; r < RB; ++r) {
      wv[r] = _mm512_loadu_si512(w + r * block_stride + g * kBlockBytes);
    }
#pragma GCC unroll 8
    for (int b = 0; b < NB; ++b) {
      const __m512i xb = broadcast_input<kSigned>(x + b * x_stride + g * kColBlock);
#pragma GCC unroll 8
      for (int r = 0; r < RB; ++r) {
        dpbusd(acc[s][r][b], xb, wv[r]);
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
    const __m512i bias = _mm512_loadu_si512(layer.bias + row);
    Requant q{};
    if constexpr (sizeof(Out) == 1) {
      q = load_requant(layer, rb + r);
    }
#pragma GCC unroll 8
    for (int b = 0; b < NB; ++b) {
      __m512i sum = bias;
#pragma GCC unroll 4
      for (int s = 0; s < S; ++s) {
        sum = _mm512_add_epi32(sum, acc[s][r][b]);
      }
      if constexpr (sizeof(Out) == 1) {  // hidden layer: uint8 activations
        _mm_storeu_si128(reinterpret_cast<__m128i*>(out + b * out_stride + row),
                         requantize16(sum, q));
      } else {  // output layer: the int32 accumulators
        _mm512_storeu_si512(out + b * out_stride + row, sum);
      }
    }
  }
}

// acc += the two s16 x s16 products of each lane (exact: the engine checked the row bound).
inline void dpwssd(__m512i& acc, __m512i x16, __m512i w16) {
  asm("vpdpwssd %2, %1, %0" : "+v"(acc) : "v"(x16), "v"(w16));
}

// The kInt16 micro-tile: the same shape as Tiles, one block being 16 rows x 2 int16 inputs.
struct Tiles16 {
  template <typename Out, int RB, int NB>
  static void tile(const PreparedLayer& layer, std::size_t rb, const std::int16_t* x,
                   std::size_t x_stride, Out* out, std::size_t out_stride);
};

template <typename Out, int RB, int NB>
void Tiles16::tile(const PreparedLayer& layer, std::size_t rb, const std::int16_t* x,
                   std::size_t x_stride, Out* out, std::size_t out_stride) {
  constexpr int S = tile_driver::group_split(RB * NB);
  static_assert(RB <= 8 && NB <= 8 && RB * NB * S + RB + 1 <= 32,
                "a tile's accumulators, weights and broadcast must fit 32 zmm");
  const std::size_t n_groups = packed::groups16(layer.inputs);
  const std::size_t block_stride = n_groups * packed::kBlockElements16;
  const std::int16_t* w = layer.weights16 + rb * block_stride;

  __m512i acc[S][RB][NB];
#pragma GCC unroll 4
  for (int s = 0; s < S; ++s) {
#pragma GCC unroll 8
    for (int r = 0; r < RB; ++r) {
#pragma GCC unroll 8
      for (int b = 0; b < NB; ++b) {
        acc[s][r][b] = _mm512_setzero_si512();
      }
    }
  }

  auto step = [&](int s, std::size_t g) __attribute__((always_inline)) {
    __m512i wv[RB];
#pragma GCC unroll 8
    for (int r = 0; r < RB; ++r) {
      wv[r] = _mm512_loadu_si512(w + r * block_stride + g * packed::kBlockElements16);
    }
#pragma GCC unroll 8
    for (int b = 0; b < NB; ++b) {
      std::int32_t pair = 0;
      std::memcpy(&pair, x + b * x_stride + g * packed::kColBlock16, sizeof(pair));
      const __m512i xb = _mm512_set1_epi32(pair);
#pragma GCC unroll 8
      for (int r = 0; r < RB; ++r) {
        dpwssd(acc[s][r][b], xb, wv[r]);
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
    const __m512i bias = _mm512_loadu_si512(layer.bias + row);
    Requant q{};
    if constexpr (sizeof(Out) == 2) {
      q = load_requant(layer, rb + r);
    }
#pragma GCC unroll 8
    for (int b = 0; b < NB; ++b) {
      __m512i sum = bias;
#pragma GCC unroll 4
      for (int s = 0; s < S; ++s) {
        sum = _mm512_add_epi32(sum, acc[s][r][b]);
      }
      if constexpr (sizeof(Out) == 2) {  // hidden layer: int16 activations
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + b * out_stride + row),
                            requantize16_int16(sum, q));
      } else {  // output layer: the int32 accumulators
        _mm512_storeu_si512(out + b * out_stride + row, sum);
      }
    }
  }
}

// Batch 1 is bound by streaming the weights, so it walks them in memory order: one row block at a
// time, which makes each layer a single sequential stream for the hardware prefetcher, with the g
// loop split 4 ways for independent vpdpbusd chains. (Measured: 4 or 8 row blocks side by side,
// i.e. 4-8 interleaved streams, and software prefetch were both slower or no better.) Larger
// batches use 4 row blocks x 6 rows: 24 accumulators, each weight load used 6 times.
constexpr int kRowBlocksBatch1 = 1;
constexpr int kRowBlocksTile = 4;
constexpr int kBatchTile = 6;

struct Avx512Vnni {
  template <bool kSigned, typename Out>
  static void run_signed(const PreparedLayer& layer, const std::uint8_t* x, std::size_t x_stride,
                         std::size_t batch, Out* out, std::size_t out_stride) {
    if (batch == 1) {
      tile_driver::sweep<Tiles<kSigned>, Out, kRowBlocksBatch1, 1>(layer, x, x_stride, batch, out,
                                                                   out_stride);
    } else {
      tile_driver::sweep<Tiles<kSigned>, Out, kRowBlocksTile, kBatchTile>(layer, x, x_stride, batch,
                                                                          out, out_stride);
    }
  }

  template <typename Out>
  static void run(const PreparedLayer& layer, const std::uint8_t* x, std::size_t x_stride,
                  std::size_t batch, Out* out, std::size_t out_stride) {
    if (layer.signed_inputs) {
      run_signed<true, Out>(layer, x, x_stride, batch, out, out_stride);
    } else {
      run_signed<false, Out>(layer, x, x_stride, batch, out, out_stride);
    }
  }

  // kInt16: the same tile shapes; one input signedness serves both.
  template <typename Out>
  static void run16(const PreparedLayer& layer, const std::int16_t* x, std::size_t x_stride,
                    std::size_t batch, Out* out, std::size_t out_stride) {
    if (batch == 1) {
      tile_driver::sweep<Tiles16, Out, kRowBlocksBatch1, 1>(layer, x, x_stride, batch, out,
                                                            out_stride);
    } else {
      tile_driver::sweep<Tiles16, Out, kRowBlocksTile, kBatchTile>(layer, x, x_stride, batch, out,
                                                                   out_stride);
    }
  }
};

#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif
// --- end of AVX-512 code -------------------------------------------------------------------------

}  // namespace

const KernelOps kAvx512VnniKernel{KernelId::kAvx512Vnni,
                                  weight_bytes,
                                  prepare,
                                  tile_driver::hidden_layer<Avx512Vnni>,
                                  tile_driver::output_layer<Avx512Vnni>,
                                  weight_bytes16,
                                  prepare16,
                                  tile_driver::hidden_layer16<Avx512Vnni>,
                                  tile_driver::output_layer16<Avx512Vnni>};

}  // namespace acas::mlp
