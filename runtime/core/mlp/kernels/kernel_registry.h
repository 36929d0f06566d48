// The kernel objects, one per folder. Only the ones for the target architecture are compiled;
// dispatch.cc refers to them under the same preprocessor conditions as the build does.
#pragma once

#include "runtime/core/mlp/kernel.h"

namespace acas::mlp {

extern const KernelOps kReferenceKernel;
#if defined(__x86_64__)
extern const KernelOps kAvx2Kernel;
extern const KernelOps kAvx512VnniKernel;
#endif
#if defined(__aarch64__)
extern const KernelOps kNeonKernel;
extern const KernelOps kNeonDotKernel;
#endif

}  // namespace acas::mlp
