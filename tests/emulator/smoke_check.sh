#!/usr/bin/env bash
# Host side of emulator_smoke: the board's candump log (can-utils log format, candump -L) holds
# the frame cansend wrote, and the link report shows vcan0 up again as a CAN device.
set -euo pipefail
out=${FCE_OUT:?FCE_OUT is not set (run through fce_test.sh)}
grep -Eq '^\([0-9]+\.[0-9]{6}\) vcan0 18DAF110#0102030405060708$' "${out}/candump.log" ||
  { echo "smoke_check: ${out}/candump.log does not hold the frame 18DAF110#0102030405060708" >&2; exit 1; }
# 280 is ARPHRD_CAN: the interface is a CAN device.
grep -q 'vcan0: <NOARP,UP,LOWER_UP>' "${out}/link.txt" && grep -qF 'link/[280]' "${out}/link.txt" ||
  { echo "smoke_check: ${out}/link.txt does not show vcan0 up as a CAN device:" >&2; cat "${out}/link.txt" >&2; exit 1; }
echo "smoke_check: candump log and link state as expected"
