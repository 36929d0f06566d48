#include "offline/gemm/bf16_gemm.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <stdexcept>
#include <string>

#if defined(__AVX512BF16__)
#include <immintrin.h>
#endif

namespace acas::offline::gemm {

namespace {

// Register tile of the vector kernel: 2 x 16 rows of C in 24 zmm accumulators (12 columns), the
// shape that keeps both FMA pipes busy with 2 loads of A and 12 broadcasts of B per depth pair.
constexpr Index kTileRows = 32;
constexpr Index kTileCols = 12;
// Columns of B packed at a time: 8 tiles, so that an A panel (32 rows x depth, 32 KiB at depth
// 512) is read from L1 by all 8 while the B block (96 KiB) stays in L2.
constexpr Index kBlockCols = 8 * kTileCols;

Index pairs_of(Index depth) {
  return (depth + 1) / 2;
}

std::uint32_t pair(float even, float odd) {
  return static_cast<std::uint32_t>(to_bf16(even)) |
         (static_cast<std::uint32_t>(to_bf16(odd)) << 16);
}

// Packs rows [first, first + count) of m into a panel `width` rows wide (rows past count are
// zero): for each pair p of m's columns, `width` words holding (m(i, 2p), m(i, 2p + 1)) as two
// bf16, the odd column zero past the depth. An A panel is rows of A; a B panel is rows of B^T.
void pack_panel(ConstView m, Index first, Index count, Index width, std::uint32_t* out) {
  const Index pairs = pairs_of(m.cols);
  const bool odd_tail = m.cols % 2 != 0;
  auto at = [&](Index i, Index p) -> std::uint32_t {
    const Index r = first + i;
    const Index c = 2 * p;
    return pair(m(r, c), c + 1 < m.cols ? m(r, c + 1) : 0.0F);
  };
  if (m.col_stride == 1) {
    // Each row's pairs are adjacent in memory: read along the row, write down the panel.
    for (Index i = 0; i < count; ++i) {
      const float* row = m.data + (first + i) * m.row_stride;
      for (Index p = 0; p < m.cols / 2; ++p) {
        out[p * width + i] = pair(row[2 * p], row[2 * p + 1]);
      }
      if (odd_tail) {
        out[(pairs - 1) * width + i] = at(i, pairs - 1);
      }
    }
  } else {
    for (Index p = 0; p < pairs; ++p) {
      for (Index i = 0; i < count; ++i) {
        out[p * width + i] = at(i, p);
      }
    }
  }
  for (Index p = 0; p < pairs; ++p) {
    std::fill(out + p * width + count, out + (p + 1) * width, 0U);
  }
}

float low_half(std::uint32_t w) {
  return from_bf16(static_cast<std::uint16_t>(w & 0xFFFFU));
}
float high_half(std::uint32_t w) {
  return from_bf16(static_cast<std::uint16_t>(w >> 16));
}

// A result that is subnormal in fp32 becomes a zero of its sign, as in VDPBF16PS.
float flush(float x) {
  return std::fpclassify(x) == FP_SUBNORMAL ? std::copysign(0.0F, x) : x;
}

void store(float sum, const float* bias, Index i, bool relu, float* out) {
  float v = bias != nullptr ? sum + bias[i] : sum;
  if (relu) {
    v = std::max(v, 0.0F);
  }
  *out = v;
}

// One tile, coefficient by coefficient, in VDPBF16PS's order: per pair, the odd product is
// added first, then the even one, each with one rounding (the products of two bf16 are exact).
void reference_tile(Index pairs, const std::uint32_t* a, const std::uint32_t* b, float* c, Index ld,
                    Index rows, Index cols, const float* bias, bool relu) {
  for (Index j = 0; j < cols; ++j) {
    for (Index i = 0; i < rows; ++i) {
      float sum = 0.0F;
      for (Index p = 0; p < pairs; ++p) {
        const std::uint32_t x = a[p * kTileRows + i];
        const std::uint32_t y = b[p * kTileCols + j];
        sum = flush(std::fma(high_half(x), high_half(y), sum));
        sum = flush(std::fma(low_half(x), low_half(y), sum));
      }
      store(sum, bias, i, relu, c + j * ld + i);
    }
  }
}

#if defined(__AVX512BF16__)
void avx512_tile(Index pairs, const std::uint32_t* a, const std::uint32_t* b, float* c, Index ld,
                 Index rows, Index cols, const float* bias, bool relu) {
  __m512 lo[kTileCols];
  __m512 hi[kTileCols];
#pragma GCC unroll 12
  for (Index j = 0; j < kTileCols; ++j) {
    lo[j] = _mm512_setzero_ps();
    hi[j] = _mm512_setzero_ps();
  }
  for (Index p = 0; p < pairs; ++p) {
    const auto a_lo = reinterpret_cast<__m512bh>(_mm512_loadu_si512(a + p * kTileRows));
    const auto a_hi = reinterpret_cast<__m512bh>(_mm512_loadu_si512(a + p * kTileRows + 16));
#pragma GCC unroll 12
    for (Index j = 0; j < kTileCols; ++j) {
      const auto y =
          reinterpret_cast<__m512bh>(_mm512_set1_epi32(static_cast<int>(b[p * kTileCols + j])));
      lo[j] = _mm512_dpbf16_ps(lo[j], a_lo, y);
      hi[j] = _mm512_dpbf16_ps(hi[j], a_hi, y);
    }
  }
  const auto mask_lo = static_cast<__mmask16>(rows >= 16 ? 0xFFFF : (1U << rows) - 1U);
  const auto mask_hi = static_cast<__mmask16>(rows >= 32   ? 0xFFFF
                                              : rows <= 16 ? 0
                                                           : (1U << (rows - 16)) - 1U);
  __m512 bias_lo = _mm512_setzero_ps();
  __m512 bias_hi = _mm512_setzero_ps();
  if (bias != nullptr) {
    bias_lo = _mm512_maskz_loadu_ps(mask_lo, bias);
    bias_hi = _mm512_maskz_loadu_ps(mask_hi, bias + 16);
  }
  const __m512 zero = _mm512_setzero_ps();
#pragma GCC unroll 12
  for (Index j = 0; j < kTileCols; ++j) {
    if (j < cols) {
      __m512 v_lo = bias != nullptr ? _mm512_add_ps(lo[j], bias_lo) : lo[j];
      __m512 v_hi = bias != nullptr ? _mm512_add_ps(hi[j], bias_hi) : hi[j];
      if (relu) {
        v_lo = _mm512_max_ps(v_lo, zero);
        v_hi = _mm512_max_ps(v_hi, zero);
      }
      _mm512_mask_storeu_ps(c + j * ld, mask_lo, v_lo);
      _mm512_mask_storeu_ps(c + j * ld + 16, mask_hi, v_hi);
    }
  }
}
#endif

}  // namespace

std::uint16_t to_bf16(float x) {
  const auto u = std::bit_cast<std::uint32_t>(x);
  if ((u & 0x7FFFFFFFU) > 0x7F800000U) {
    return static_cast<std::uint16_t>((u >> 16) | 0x40U);  // quiet, whatever the payload
  }
  return static_cast<std::uint16_t>((u + 0x7FFFU + ((u >> 16) & 1U)) >> 16);
}

float from_bf16(std::uint16_t bits) {
  const auto u = static_cast<std::uint32_t>(bits) << 16;
  if ((u & 0x7F800000U) == 0) {
    return std::bit_cast<float>(u & 0x80000000U);
  }
  return std::bit_cast<float>(u);
}

Kernel built_kernel() {
#if defined(__AVX512BF16__)
  return Kernel::kAvx512Bf16;
#else
  return Kernel::kReference;
#endif
}

const char* kernel_name(Kernel kernel) {
  return kernel == Kernel::kAvx512Bf16 ? "avx512_bf16" : "reference";
}

void PackedA::pack(ConstView a) {
  rows_ = a.rows;
  depth_ = a.cols;
  const Index pairs = pairs_of(depth_);
  const Index panels = (rows_ + kTileRows - 1) / kTileRows;
  panels_.resize(static_cast<std::size_t>(panels * pairs * kTileRows));
  for (Index q = 0; q < panels; ++q) {
    pack_panel(a, q * kTileRows, std::min(kTileRows, rows_ - q * kTileRows), kTileRows,
               panels_.data() + q * pairs * kTileRows);
  }
}

void multiply(const PackedA& a, ConstView b, View c, const Epilogue& epilogue, Workspace& workspace,
              Kernel kernel) {
  if (b.rows != a.depth() || c.rows != a.rows() || c.cols != b.cols) {
    throw std::invalid_argument("gemm::multiply: shapes " + std::to_string(a.rows()) + "x" +
                                std::to_string(a.depth()) + " * " + std::to_string(b.rows) + "x" +
                                std::to_string(b.cols) + " -> " + std::to_string(c.rows) + "x" +
                                std::to_string(c.cols) + " do not agree");
  }
#if !defined(__AVX512BF16__)
  if (kernel == Kernel::kAvx512Bf16) {
    throw std::invalid_argument("gemm::multiply: this build has no AVX512_BF16 kernel");
  }
#endif
  const Index pairs = pairs_of(a.depth());
  const ConstView bt = b.transposed();
  workspace.panels.resize(static_cast<std::size_t>(kBlockCols * pairs));
  std::uint32_t* packed = workspace.panels.data();
  for (Index j0 = 0; j0 < b.cols; j0 += kBlockCols) {
    const Index block = std::min(kBlockCols, b.cols - j0);
    for (Index t = 0; t * kTileCols < block; ++t) {
      pack_panel(bt, j0 + t * kTileCols, std::min(kTileCols, block - t * kTileCols), kTileCols,
                 packed + t * pairs * kTileCols);
    }
    for (Index i0 = 0; i0 < a.rows(); i0 += kTileRows) {
      const std::uint32_t* panel = a.panels() + i0 * pairs;
      const float* bias = epilogue.bias != nullptr ? epilogue.bias + i0 : nullptr;
      const Index rows = std::min(kTileRows, a.rows() - i0);
      for (Index t = 0; t * kTileCols < block; ++t) {
        const Index cols = std::min(kTileCols, block - t * kTileCols);
        float* tile = c.data + i0 + (j0 + t * kTileCols) * c.ld;
        const std::uint32_t* b_panel = packed + t * pairs * kTileCols;
#if defined(__AVX512BF16__)
        if (kernel == Kernel::kAvx512Bf16) {
          avx512_tile(pairs, panel, b_panel, tile, c.ld, rows, cols, bias, epilogue.relu);
          continue;
        }
#endif
        reference_tile(pairs, panel, b_panel, tile, c.ld, rows, cols, bias, epilogue.relu);
      }
    }
  }
}

}  // namespace acas::offline::gemm
