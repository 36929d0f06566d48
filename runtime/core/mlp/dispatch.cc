#include "runtime/core/mlp/dispatch.h"

#include <cstdlib>
#include <cstring>

#include "runtime/core/mlp/kernels/kernel_registry.h"

#if defined(__aarch64__) && defined(__linux__)
#include <asm/hwcap.h>
#include <sys/auxv.h>
#endif

namespace acas::mlp {
namespace {

struct NamedKernel {
  KernelId id;
  const char* name;
};
constexpr NamedKernel kNames[kKernelCount] = {{KernelId::kReference, "reference"},
                                              {KernelId::kAvx2, "avx2"},
                                              {KernelId::kAvx512Vnni, "avx512vnni"},
                                              {KernelId::kNeon, "neon"},
                                              {KernelId::kNeonDot, "neon-dot"}};

// Fastest first.
constexpr KernelId kPreference[kKernelCount] = {KernelId::kAvx512Vnni, KernelId::kNeonDot,
                                                KernelId::kAvx2, KernelId::kNeon,
                                                KernelId::kReference};

bool cpu_supports(KernelId id, const CpuFeatures& cpu) {
  switch (id) {
    case KernelId::kReference:
      return true;
    case KernelId::kAvx2:
      return cpu.avx2;
    case KernelId::kAvx512Vnni:
      return cpu.avx512_vnni;
    case KernelId::kNeon:
      return cpu.neon;
    case KernelId::kNeonDot:
      return cpu.neon_dot;
  }
  return false;
}

}  // namespace

const char* to_string(KernelId id) {
  for (const NamedKernel& k : kNames) {
    if (k.id == id) {
      return k.name;
    }
  }
  return "unknown";
}

const char* to_string(DispatchStatus status) {
  switch (status) {
    case DispatchStatus::kOk:
      return "ok";
    case DispatchStatus::kUnknownKernel:
      return "unknown kernel name (reference, avx2, avx512vnni, neon, neon-dot)";
    case DispatchStatus::kKernelNotBuilt:
      return "kernel not built for this architecture";
    case DispatchStatus::kCpuUnsupported:
      return "kernel not supported by this CPU";
  }
  return "unknown dispatch status";
}

bool parse_kernel_id(const char* name, KernelId* id) {
  for (const NamedKernel& k : kNames) {
    if (std::strcmp(k.name, name) == 0) {
      *id = k.id;
      return true;
    }
  }
  return false;
}

const KernelOps* kernel_ops(KernelId id) {
  switch (id) {
    case KernelId::kReference:
      return &kReferenceKernel;
#if defined(__x86_64__)
    case KernelId::kAvx2:
      return &kAvx2Kernel;
    case KernelId::kAvx512Vnni:
      return &kAvx512VnniKernel;
#endif
#if defined(__aarch64__)
    case KernelId::kNeon:
      return &kNeonKernel;
    case KernelId::kNeonDot:
      return &kNeonDotKernel;
#endif
    default:
      return nullptr;
  }
}

CpuFeatures detect_cpu_features() {
  CpuFeatures cpu;
#if defined(__x86_64__)
  // The compiler's builtin checks CPUID and that the OS saves the wide registers (XGETBV).
  __builtin_cpu_init();
  cpu.avx2 = static_cast<bool>(__builtin_cpu_supports("avx2"));
  cpu.avx512_vnni = static_cast<bool>(__builtin_cpu_supports("avx512f")) &&
                    static_cast<bool>(__builtin_cpu_supports("avx512bw")) &&
                    static_cast<bool>(__builtin_cpu_supports("avx512vl")) &&
                    static_cast<bool>(__builtin_cpu_supports("avx512vnni"));
#elif defined(__aarch64__)
  cpu.neon = true;  // Advanced SIMD is mandatory in AArch64
#if defined(__linux__)
  // The one OS query in core/: user space cannot read the ID registers itself.
  cpu.neon_dot = (getauxval(AT_HWCAP) & HWCAP_ASIMDDP) != 0;
#endif
#endif
  return cpu;
}

bool kernel_available(KernelId id, const CpuFeatures& cpu) {
  return kernel_ops(id) != nullptr && cpu_supports(id, cpu);
}

KernelRequest kernel_request(const char* flag) {
  if (flag != nullptr && flag[0] != '\0') {
    return {flag, "--kernel"};
  }
  // Read once, at start-up, by the thread that chooses the kernel; nothing sets it meanwhile.
  const char* environment = std::getenv("ACAS_KERNEL");
  if (environment != nullptr && environment[0] != '\0') {
    return {environment, "ACAS_KERNEL"};
  }
  return {};
}

DispatchStatus select_kernel(const char* forced, const CpuFeatures& cpu, const KernelOps** out) {
  if (forced == nullptr || forced[0] == '\0') {
    for (KernelId id : kPreference) {
      if (kernel_available(id, cpu)) {
        *out = kernel_ops(id);
        return DispatchStatus::kOk;
      }
    }
  }
  KernelId id = KernelId::kReference;
  if (!parse_kernel_id(forced, &id)) {
    return DispatchStatus::kUnknownKernel;
  }
  if (kernel_ops(id) == nullptr) {
    return DispatchStatus::kKernelNotBuilt;
  }
  if (!cpu_supports(id, cpu)) {
    return DispatchStatus::kCpuUnsupported;
  }
  *out = kernel_ops(id);
  return DispatchStatus::kOk;
}

}  // namespace acas::mlp
