#!/usr/bin/env bash
# The project's test command (README, .ci/run): installs what is needed (Slurm included, for
# tune_slurm_test), then builds and runs the default suite in three configurations: the host
# build, the host build under ASan+UBSan, and the aarch64 flight-computer build under qemu-user.
# Each runs with what this machine must be able to run declared (tools/host_requirements.sh), so
# a test skipped for want of something the machine has fails instead. Last, the release preset
# is compiled without tests and with the benchmarks (what README's own build command builds; it
# must not need tests/). Ends by listing every skipped test and why. Longer suites have labels of
# their own (README).
set -euo pipefail
cd "$(dirname "$0")/.."

bash tools/setup.sh --slurm

jobs=$(nproc)
results=$(mktemp -d)
trap 'rm -rf "${results}"' EXIT
status=0
for preset in dev asan aarch64; do
  echo "=== ${preset}: configure, build, test"
  # The benchmarks are compiled once, by the release build below.
  cmake --preset "${preset}" -DACAS_BUILD_BENCH=OFF >/dev/null
  cmake --build --preset "${preset}" -j "${jobs}"
  (
    eval "$(bash tools/host_requirements.sh "${preset}")"
    echo "${preset}: this host must run kernels ${ACAS_REQUIRE_KERNELS:-none}, features ${ACAS_REQUIRE_FEATURES:-none}"
    ctest --preset "${preset}" -j "${jobs}" --output-junit "${results}/${preset}.xml"
  ) || status=$?
  [ "${status}" -eq 0 ] || break
done

if [ "${status}" -eq 0 ]; then
  echo "=== release: compile everything but the tests, benchmarks included"
  cmake --preset release -DACAS_BUILD_TESTS=OFF -DACAS_BUILD_BENCH=ON >/dev/null
  cmake --build --preset release -j "${jobs}"
fi

echo "=== skipped tests"
junit=()
for f in "${results}"/*.xml; do
  [ -e "${f}" ] && junit+=("$(basename "${f}" .xml)=${f}")
done
skips=$([ ${#junit[@]} -eq 0 ] || python3 tools/list_skips.py "${junit[@]}")
echo "${skips:-none}"
exit "${status}"
