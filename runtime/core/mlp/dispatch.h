// Kernel choice at start-up: the best kernel the CPU supports, unless one is forced by name
// (a program's --kernel flag, else the ACAS_KERNEL environment variable).
#pragma once

#include <cstdint>

#include "runtime/core/mlp/kernel.h"

namespace acas::mlp {

struct CpuFeatures {
  bool avx2 = false;
  bool avx512_vnni = false;  // together with AVX-512 F, BW and VL, which the kernel also uses
  bool neon = false;
  bool neon_dot = false;
};

CpuFeatures detect_cpu_features();

// True when this build contains the kernel and the CPU can run it.
bool kernel_available(KernelId id, const CpuFeatures& cpu);

enum class DispatchStatus : std::uint8_t { kOk, kUnknownKernel, kKernelNotBuilt, kCpuUnsupported };
const char* to_string(DispatchStatus status);

// Parses a printable kernel name (see to_string(KernelId)).
bool parse_kernel_id(const char* name, KernelId* id);

// What a program was asked to run, by the one rule acas-fc, acas, its tune tasks, the benchmarks
// and the tests share: `flag` (the program's --kernel; null or empty when not given), else
// ACAS_KERNEL, else nothing (`name` empty: the fastest). `source` names where `name` came from, for
// the caller's error message.
struct KernelRequest {
  const char* name = "";
  const char* source = "fastest available";
};
KernelRequest kernel_request(const char* flag);

// `forced` null or empty: the fastest available kernel. Otherwise exactly that kernel, or an
// error saying why it cannot run here.
DispatchStatus select_kernel(const char* forced, const CpuFeatures& cpu, const KernelOps** out);

}  // namespace acas::mlp
