#!/usr/bin/env bash
# The project's test command (README, .ci/run): installs what is needed, then builds and runs the
# default suite in three configurations: the host build, the host build under ASan+UBSan, and the
# aarch64 flight-computer build under qemu-user. Longer suites have labels of their own (README).
set -euo pipefail
cd "$(dirname "$0")/.."

bash tools/setup.sh

jobs=$(nproc)
for preset in dev asan aarch64; do
  echo "=== ${preset}: configure, build, test"
  # The benchmarks are built and run by their own commands (README, release preset); leaving them
  # out here keeps the suite's build time down.
  cmake --preset "${preset}" -DACAS_BUILD_BENCH=OFF >/dev/null
  cmake --build --preset "${preset}" -j "${jobs}"
  ctest --preset "${preset}" -j "${jobs}"
done
