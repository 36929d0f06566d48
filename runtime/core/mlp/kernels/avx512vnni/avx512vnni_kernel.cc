// PLACEHOLDER until the real kernel lands: forwards to the reference kernel.
#include "runtime/core/mlp/kernels/kernel_registry.h"
namespace acas::mlp {
const KernelOps kAvx512VnniKernel{KernelId::kAvx512Vnni, kReferenceKernel.weight_bytes, kReferenceKernel.prepare, kReferenceKernel.hidden_layer, kReferenceKernel.output_layer};
}
