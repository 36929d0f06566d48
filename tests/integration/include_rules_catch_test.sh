#!/usr/bin/env bash
# include_rules_catches_a_wrong_include: include_rules_test.sh fails, naming the file, the line
# and the rule, on a tree with one wrong include of each kind.
set -euo pipefail
check=$1
work=$(mktemp -d)
trap 'rm -rf "${work}"' EXIT
mkdir -p "${work}/runtime/core/x" "${work}/offline/y" "${work}/tools/z" "${work}/runtime/platform/w" \
  "${work}/offline/optimize" "${work}/offline/tune" "${work}/offline/common"
printf '#include <cstdio>\n#include "runtime/core/can/frame.h"\n#include "runtime/platform/linux/flight_loop.h"\n' \
  > "${work}/runtime/core/x/a.h"
printf '#include "offline/eval/evaluate.h"\n' > "${work}/runtime/platform/w/b.cc"
printf '#include "runtime/platform/linux/unix_transport.h"\n' > "${work}/offline/y/c.cc"
printf '#include "offline/eval/evaluate.h"\n#include "tests/support/dbc.h"\n' > "${work}/tools/z/d.cc"
printf '#include "offline/common/counter_rng.h"\n#include "offline/tune/study.h"\n' \
  > "${work}/offline/optimize/e.cc"
if bash "${check}" "${work}" runtime/core/x/a.h runtime/platform/w/b.cc offline/y/c.cc tools/z/d.cc \
  offline/optimize/e.cc \
  2> "${work}/err"; then
  echo "include_rules_catches_a_wrong_include: the wrong includes passed" >&2
  exit 1
fi
for expected in "runtime/core/x/a.h:3:" "runtime/platform/w/b.cc:1:" "offline/y/c.cc:1:" \
  "tools/z/d.cc:2:" "offline/optimize/e.cc:2:" "5 include(s)"; do
  grep -q "${expected}" "${work}/err" ||
    { echo "include_rules_catches_a_wrong_include: no '${expected}' in: $(cat "${work}/err")" >&2; exit 1; }
done
echo "include_rules_catches_a_wrong_include: caught all five"
