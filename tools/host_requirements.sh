#!/usr/bin/env bash
# Prints, as shell assignments, what a test preset must run on this machine, so that a test it
# could run but skips fails instead (tests/support/host_requirements.h):
#   ACAS_REQUIRE_KERNELS   int8 / int16 kernels: from the CPU's flags for a host preset; neon and
#                          neon-dot for the aarch64 preset (qemu-user -cpu max has both)
#   ACAS_REQUIRE_FEATURES  bf16 (the CPU has AVX512_BF16: the training kernel is built for it),
#                          candump-tools (tools/setup.sh installs them), can and can-admin (when
#                          ACAS_TEST_CAN_IFACE / ACAS_TEST_CAN_ADMIN name an interface to use)
# Usage: eval "$(tools/host_requirements.sh PRESET)"; a variable already set is kept.
set -euo pipefail
preset=${1:?usage: host_requirements.sh PRESET}

flags=$(grep -m1 '^flags' /proc/cpuinfo 2>/dev/null || true)
has() { [[ " ${flags#*:} " == *" $1 "* ]]; }

kernels=()
features=(candump-tools)
if [ "${preset}" = aarch64 ]; then
  kernels=(neon neon-dot)
else
  case "$(uname -m)" in
    x86_64)
      has avx2 && kernels+=(avx2)
      has avx512f && has avx512bw && has avx512vl && has avx512_vnni && kernels+=(avx512vnni)
      has avx512_bf16 && features+=(bf16)
      ;;
    aarch64)
      kernels+=(neon)
      has asimddp && kernels+=(neon-dot)
      ;;
  esac
fi
[ -n "${ACAS_TEST_CAN_IFACE:-}" ] && features+=(can)
[ "${ACAS_TEST_CAN_ADMIN:-}" = 1 ] && features+=(can-admin)

join() { local IFS=,; echo "$*"; }
echo "export ACAS_REQUIRE_KERNELS=${ACAS_REQUIRE_KERNELS-$(join "${kernels[@]}")}"
echo "export ACAS_REQUIRE_FEATURES=${ACAS_REQUIRE_FEATURES-$(join "${features[@]}")}"
