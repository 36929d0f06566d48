// Mixed-precision matrix products for training: C = op(A) op(B) with both operands rounded to
// bfloat16 (to nearest, ties to even) and the products summed in fp32. This is what AVX512_BF16's
// VDPBF16PS computes, at twice the multiply-adds per cycle of fp32 FMA on the CPUs that have it
// (Zen 4/5, Cooper Lake, Sapphire Rapids); the precision is the usual mixed-precision trade
// (8-bit significands in, 24-bit sums), and the optimizer keeps its fp32 master weights.
//
// Every coefficient of C is one dot product over the whole depth, summed in a fixed order, so a
// result does not depend on how a caller cuts C's columns between threads, nor on the kernel:
// the reference kernel (portable C++, used where the build has no AVX512_BF16) gives the same
// bits as the vector one (bf16_gemm_test checks it).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace acas::offline::gemm {

using Index = std::ptrdiff_t;

// A read-only strided matrix: element (r, c) is data[r * row_stride + c * col_stride], so a
// transpose is a swap of the strides and needs no copy.
struct ConstView {
  const float* data = nullptr;
  Index rows = 0, cols = 0;
  Index row_stride = 1, col_stride = 0;

  ConstView transposed() const { return {data, cols, rows, col_stride, row_stride}; }
  float operator()(Index r, Index c) const { return data[r * row_stride + c * col_stride]; }
};

// A column-major destination with leading dimension `ld`.
struct View {
  float* data = nullptr;
  Index rows = 0, cols = 0;
  Index ld = 0;
};

// Eigen's column-major matrices and blocks of them, as views.
template <typename Matrix>
ConstView const_view(const Matrix& m) {
  return {m.data(), m.rows(), m.cols(), m.innerStride(), m.outerStride()};
}
template <typename Matrix>
View view(Matrix&& m) {
  return {m.data(), m.rows(), m.cols(), m.outerStride()};
}

// The kernel the build has: AVX512_BF16 where the compiler targets it, the reference otherwise.
enum class Kernel : std::uint8_t { kReference, kAvx512Bf16 };
Kernel built_kernel();
const char* kernel_name(Kernel kernel);

// What is applied to each coefficient after its dot product: a per-row bias, then ReLU.
struct Epilogue {
  const float* bias = nullptr;  // rows(A) values, or none
  bool relu = false;
};

// Per-thread scratch for the right operand's packed blocks; one per thread that multiplies.
struct Workspace {
  std::vector<std::uint32_t> panels;
};

// The left operand, rounded and packed once for any number of products against it (a layer's
// weights are packed once per update and read by every thread's share of the batch).
class PackedA {
 public:
  void pack(ConstView a);  // storage grows to the largest operand packed and is then reused
  Index rows() const { return rows_; }
  Index depth() const { return depth_; }
  const std::uint32_t* panels() const { return panels_.data(); }

 private:
  Index rows_ = 0;
  Index depth_ = 0;
  std::vector<std::uint32_t> panels_;
};

// c = a * b, then the epilogue. c must be a.rows() x b.cols() and b a.depth() deep; c may not
// overlap b. Throws std::invalid_argument on mismatched shapes.
void multiply(const PackedA& a, ConstView b, View c, const Epilogue& epilogue, Workspace& workspace,
              Kernel kernel = built_kernel());

// bfloat16 rounding (to nearest, ties to even; NaN stays NaN) and its widening, as the
// products use them: a bf16 subnormal is read as zero, as VDPBF16PS reads it.
std::uint16_t to_bf16(float x);
float from_bf16(std::uint16_t bits);

}  // namespace acas::offline::gemm
