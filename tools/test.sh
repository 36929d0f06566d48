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
  cmake --preset "${preset}" >/dev/null
  cmake --build --preset "${preset}" -j "${jobs}"
  ctest --preset "${preset}" -j "${jobs}"
done
