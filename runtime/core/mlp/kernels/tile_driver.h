// The loop structure every optimized kernel shares: the sweep over row blocks, the batch tiles
// inside it, the remainder rows dispatched to a tile instantiation of their own size, and the
// hidden / output layer entry points. A kernel supplies only its micro-tile and the choice of
// tile shape; this file supplies the rest, once for all of them.
//
// ISA containment: include this header INSIDE the kernel's ISA region (after
// `#pragma GCC target(...)` in the x86 kernels, anywhere in the +dotprod translation unit of
// neon_dot), and after kernel.h and packed_layout.h, whose declarations it uses. It has no
// #include of its own, and everything in it is a template in an unnamed namespace: each kernel's
// translation unit instantiates its own copy, compiled for that kernel's ISA and with internal
// linkage, so none of it can be emitted as a weak/COMDAT symbol that baseline code links to.
#pragma once

namespace acas::mlp::tile_driver {
namespace {  // NOLINT(cert-dcl59-cpp): per-TU instantiation is the point (see above)

// Independent accumulator chains of a micro-tile: when the tile alone has too few to cover the
// multiply-add latency (batch 1, last layer), it splits its group loop S = group_split(chains)
// ways, each way with its own accumulators.
constexpr int group_split(int chains) {
  return chains >= 8 ? 1 : (chains >= 4 ? 2 : 4);
}

// What a kernel supplies as `Tiles`:
//
//   template <typename Out, int RB, int NB>
//   static void tile(const PreparedLayer& layer, std::size_t rb, const In* x,
//                    std::size_t x_stride, Out* out, std::size_t out_stride);
//
// computing row blocks rb..rb+RB-1 for batch rows x[0..NB-1] (x_stride elements apart) into out
// (rows out_stride apart, already offset to the tile's first batch row). Precision::kInt8: In =
// std::uint8_t, uint8 requantized outputs for Out = std::uint8_t (hidden layers), int32
// accumulators for Out = std::int32_t (output layer). Precision::kInt16: In = std::int16_t, and
// Out = std::int16_t for hidden layers.

// The last `rows` (< K + 1) batch rows that do not fill a whole tile: one instantiation per size.
template <class Tiles, typename In, typename Out, int RB, int K>
void tile_remainder(std::size_t rows, const PreparedLayer& layer, std::size_t rb, const In* x,
                    std::size_t x_stride, Out* out, std::size_t out_stride) {
  if constexpr (K > 0) {
    if (rows == K) {
      Tiles::template tile<Out, RB, K>(layer, rb, x, x_stride, out, out_stride);
    } else {
      tile_remainder<Tiles, In, Out, RB, K - 1>(rows, layer, rb, x, x_stride, out, out_stride);
    }
  }
}

// All batch rows for RB row blocks starting at rb. The row blocks are the outer loop so that
// their weights stay in L1 while every batch tile passes over them.
template <class Tiles, typename In, typename Out, int RB, int NB>
void batch_sweep(const PreparedLayer& layer, std::size_t rb, const In* x, std::size_t x_stride,
                 std::size_t batch, Out* out, std::size_t out_stride) {
  std::size_t b = 0;
  for (; b + NB <= batch; b += NB) {
    Tiles::template tile<Out, RB, NB>(layer, rb, x + b * x_stride, x_stride, out + b * out_stride,
                                      out_stride);
  }
  tile_remainder<Tiles, In, Out, RB, NB - 1>(batch - b, layer, rb, x + b * x_stride, x_stride,
                                             out + b * out_stride, out_stride);
}

// The whole layer in tiles of RB row blocks x NB batch rows; the row blocks left over after the
// groups of RB go one at a time. Bounds: row_blocks <= kMaxWidth / 16 (the engine validated the
// widths), batch <= kMaxBatch (Engine::check_call).
template <class Tiles, typename Out, int RB, int NB, typename In>
void sweep(const PreparedLayer& layer, const In* x, std::size_t x_stride, std::size_t batch,
           Out* out, std::size_t out_stride) {
  const std::size_t n_rb = packed::row_blocks(layer.outputs);
  std::size_t rb = 0;
  for (; rb + RB <= n_rb; rb += RB) {
    batch_sweep<Tiles, In, Out, RB, NB>(layer, rb, x, x_stride, batch, out, out_stride);
  }
  for (; rb < n_rb; ++rb) {  // never runs for RB = 1 (kept plain: GCC inlines differently)
    batch_sweep<Tiles, In, Out, 1, NB>(layer, rb, x, x_stride, batch, out, out_stride);
  }
}

// The KernelOps entry points. `Kernel::run<Out>` (same parameters as sweep) picks the tiles and
// their shape for the layer, typically by calling sweep.
template <class Kernel>
void hidden_layer(const PreparedLayer& layer, const std::uint8_t* x, std::size_t x_stride,
                  std::size_t batch, std::uint8_t* y, std::size_t y_stride) {
  Kernel::template run<std::uint8_t>(layer, x, x_stride, batch, y, y_stride);
}

template <class Kernel>
void output_layer(const PreparedLayer& layer, const std::uint8_t* x, std::size_t x_stride,
                  std::size_t batch, std::int32_t* acc, std::size_t acc_stride) {
  Kernel::template run<std::int32_t>(layer, x, x_stride, batch, acc, acc_stride);
}

// The kInt16 entry points: `Kernel::run16<Out>` with int16 inputs.
template <class Kernel>
void hidden_layer16(const PreparedLayer& layer, const std::int16_t* x, std::size_t x_stride,
                    std::size_t batch, std::int16_t* y, std::size_t y_stride) {
  Kernel::template run16<std::int16_t>(layer, x, x_stride, batch, y, y_stride);
}

template <class Kernel>
void output_layer16(const PreparedLayer& layer, const std::int16_t* x, std::size_t x_stride,
                    std::size_t batch, std::int32_t* acc, std::size_t acc_stride) {
  Kernel::template run16<std::int32_t>(layer, x, x_stride, batch, acc, acc_stride);
}

}  // namespace
}  // namespace acas::mlp::tile_driver
