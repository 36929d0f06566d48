#!/bin/sh
# The demo's part on the emulated flight computer (tools/fce; busybox sh): acas-fc arms the signed
# blob on vcan0 in sync mode, the track streamer plays the encounters to it in closed loop and
# prints each advisory as it comes back; the report, the CAN record and the flight binary's log
# go to /out for the host.
set -u
data=/guest/data
/guest/acas-fc --can vcan0 --blob "${data}/policy.blob" --pubkey "${data}/signer.pub" --mode sync \
  >/out/acas-fc.log 2>&1 &
fc=$!
/guest/acas stream --can vcan0 --encounters "${data}/stream.enc" --mode sync --closed-loop \
  --report /out/report.json --record /out/can.log
status=$?
kill "${fc}" 2>/dev/null
wait "${fc}"
exit "${status}"
