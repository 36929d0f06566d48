#!/usr/bin/env bash
# Installs everything the build, the tests, the demo and the aarch64 cross-build need, from
# Debian 12's apt repositories. Idempotent: packages already present are left as they are, and
# apt-get update runs only when something is missing.
set -euo pipefail

if [ "$(id -u)" -ne 0 ]; then
  SUDO=sudo
  command -v sudo >/dev/null || { echo "setup.sh: not root and sudo not found; run as root" >&2; exit 1; }
else
  SUDO=
fi

host_packages=(
  build-essential cmake ninja-build pkg-config git ca-certificates
  clang-format clang-tidy
  clang-14 libclang-rt-14-dev  # the fuzz preset: clang++ with libFuzzer and the sanitizer runtimes
  libeigen3-dev libsodium-dev nlohmann-json3-dev libcli11-dev
  libgtest-dev libgmock-dev googletest libbenchmark-dev
  g++-aarch64-linux-gnu qemu-user-static
  libcairo2-dev  # acas plot: PNG and SVG
  libsqlite3-dev  # acas tune: the study file
  qemu-system-arm cpio  # tools/fce, the emulated flight computer (it downloads the board's arm64 .debs)
  json-schema-test-suite  # offline_json_schema_suite_test: the official JSON-Schema-Test-Suite
  can-utils python3-can  # stream_test: the candump logs we write are read by log2long and python-can
  python3-torch python3-onnx python3-numpy  # onnx_roundtrip_test: PyTorch's ONNX and the onnx checker
)
for arg in "$@"; do
  case "${arg}" in
    # What the comparison benchmarks run against (tools/bench): Debian's PyTorch (in the list
    # above), with the threaded OpenBLAS it needs to be measured fairly (without it, the
    # reference BLAS makes it about ten times slower).
    --bench) host_packages+=(libopenblas0-pthread) ;;
    # A one-node Slurm and munge for tune_slurm_test, which the test command runs
    # (tests/integration/tune_slurm_test.sh configures and starts the daemons itself).
    --slurm) host_packages+=(slurmctld slurmd slurm-client munge) ;;
    *) echo "setup.sh: unknown option ${arg}; options: --bench, --slurm" >&2; exit 2 ;;
  esac
done
# The flight computer is aarch64: its binaries link libsodium statically from Debian's arm64 build.
arm64_packages=(libsodium-dev:arm64)

if ! dpkg --print-foreign-architectures | grep -qx arm64; then
  $SUDO dpkg --add-architecture arm64
  need_update=1
fi

missing=()
for p in "${host_packages[@]}" "${arm64_packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done

if [ ${#missing[@]} -gt 0 ] || [ -n "${need_update:-}" ]; then
  $SUDO apt-get update -q
fi
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup.sh: installing ${missing[*]}"
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
else
  echo "setup.sh: all packages present"
fi
