#!/bin/sh
# Runs on the emulated board (tools/fce): vcan0 is up, a frame goes round through can-utils
# (logged to /out for the host to check), the interface goes down (sending fails) and up again,
# and the platform's transport tests run on the real vcan0, including their down/up and
# delete/re-create cases.
set -u
fail() {
  echo "smoke: $*" >&2
  exit 1
}

flags=$(cat /sys/class/net/vcan0/flags)
[ $((flags & 1)) -eq 1 ] || fail "vcan0 is not up (flags ${flags})"

# candump may not be listening yet when the first frame goes out, so send until it has logged one
# (bounded: 100 tries, 10 s).
candump -L -n 1 vcan0 >/out/candump.log &
dump=$!
tries=0
while kill -0 "${dump}" 2>/dev/null; do
  tries=$((tries + 1))
  [ "${tries}" -le 100 ] || fail "candump logged no frame after 100 sends"
  cansend vcan0 18DAF110#0102030405060708 || fail "cansend on vcan0 failed"
  sleep 0.1
done
wait "${dump}" || fail "candump failed"

ip link set vcan0 down || fail "ip link set vcan0 down"
if cansend vcan0 123#00 2>/dev/null; then fail "cansend succeeded on vcan0 while it was down"; fi
ip link set vcan0 up || fail "ip link set vcan0 up"
cansend vcan0 123#00 || fail "cansend failed after vcan0 came back up"

ACAS_TEST_CAN_IFACE=vcan0 ACAS_TEST_CAN_ADMIN=1 /guest/platform_linux_test ||
  fail "the platform transport tests failed on vcan0"
ip link show vcan0 >/out/link.txt || fail "ip link show vcan0"
echo "smoke: vcan0 up, frames sent and received, down and up again, transports pass on vcan0"
