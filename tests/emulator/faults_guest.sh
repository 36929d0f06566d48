#!/bin/sh
# emulator_faults, on the board: one boot, four phases, each logged with candump -L to /out and
# decoded there by the board's acas (faults_check.sh reads the .txt files on the host).
#   1 blob_fault:  a copy of the fixture blob with one bit flipped, acas-fc in sync mode, the
#                  streamer asking for advisories: FAULT (blob rejected), no ADVISORY.
#   2 bad_frames:  the real blob in sync mode; hand-made frames (below) with a bad CRC and a
#                  repeated rolling counter between two good cycles: counted, ignored.
#   3 link:        acas-fc in real time; vcan0 set down for 3 s and up again.
#   4 track_loss:  the same acas-fc: the streamer in real time with the intruder's track stopped
#                  after 5 cycles (acas stream --stop-intruder-after): back to ARMED and
#                  advising, then DEGRADED (track dropped) after the coast time, heartbeat 1 Hz.
. /guest/e2e_lib.sh

# --- 1: one flipped bit -------------------------------------------------------------------------
flipped=/tmp/flipped.blob
cp "${DATA}/policy.blob" "${flipped}" || fail "cp policy.blob"
size=$(wc -c <"${flipped}")
offset=$((size / 2))
byte=$(od -An -tu1 -j "${offset}" -N 1 "${flipped}" | tr -d ' ')
# shellcheck disable=SC2059
printf "\\$(printf '%03o' $((byte ^ 16)))" | dd of="${flipped}" bs=1 seek="${offset}" conv=notrunc 2>/dev/null ||
  fail "could not flip a bit of ${flipped}"
cmp -s "${DATA}/policy.blob" "${flipped}" && fail "the bit flip did not change ${flipped}"
echo "blob: bit 4 of byte ${offset} (of ${size}) flipped, ${byte} -> $((byte ^ 16))" >/out/flip.txt

start_candump /out/blob_fault.log
start_fc sync "${flipped}" /out/acas-fc-blob-fault.log
# The streamer asks for advisories and gets none: it reports the cycle with the unit's mode.
/guest/acas stream --can vcan0 --encounters "${DATA}/faults.enc" --mode sync --timeout-ms 500 \
  --quiet --report /out/blob_fault_report.json >/out/blob_fault_stream.txt 2>&1 &&
  fail "acas stream got advisories from a unit with a corrupted blob"
sleep 2  # two more heartbeats
stop_fc
stop_candump
decode /out/blob_fault.log

# --- 2: bad CRC and bad counter -----------------------------------------------------------------
# Frames of schemas/acas.dbc built by hand (CRC-8/SAE-J1850 over the identifier and bytes 1..):
own0=0AC50030#0D10000A00000000   # OWNSHIP_STATE counter 0, NavValid, VelNorth 160 ft/s
sync1=0AC50020#FE1001000000      # SYNC counter 0, Reset, Cycle 1
badcrc=0AC50020#C00103000000     # SYNC counter 1, Cycle 2 with bit 16 flipped after the CRC
repeat=0AC50020#AA0002000000     # SYNC counter 0 again (a repeat), Cycle 2, CRC good
own1=0AC50030#5011000A00000000   # OWNSHIP_STATE counter 1
sync2=0AC50020#C00102000000      # SYNC counter 1, Cycle 2
start_candump /out/bad_frames.log
start_fc sync "${DATA}/policy.blob" /out/acas-fc-bad-frames.log
wait_for_frame /out/bad_frames.log 0AC50050  # the first heartbeat: the blob is loaded
for f in "${own0}" "${sync1}" - "${badcrc}" "${repeat}" - "${own1}" "${sync2}" -; do
  if [ "${f}" = - ]; then
    sleep 0.5  # the cycle's answer is on the bus before the next frame
  else
    cansend vcan0 "${f}" || fail "cansend ${f}"
  fi
done
stop_fc
stop_candump
decode /out/bad_frames.log

# --- 3 and 4: one real-time acas-fc -------------------------------------------------------------
start_candump /out/link.log
start_fc realtime "${DATA}/policy.blob" /out/acas-fc-realtime.log
wait_for_frame /out/link.log 0AC50050
sleep 2
ip link set vcan0 down || fail "ip link set vcan0 down"
sleep 3
ip link set vcan0 up || fail "ip link set vcan0 up"
# candump ends with the interface ("read: Network is down"); a new one logs the rest. The
# stream starts once acas-fc is heard again (it reopens its socket at its next cycle).
stop_candump
start_candump /out/track_loss.log
wait_for_frame /out/track_loss.log 0AC50050
/guest/acas stream --can vcan0 --encounters "${DATA}/faults.enc" --mode realtime \
  --stop-intruder-after 5 --quiet --report /out/track_loss_report.json >/out/track_loss_stream.txt 2>&1 ||
  fail "acas stream --mode realtime --stop-intruder-after 5 failed: $(tail -n 1 /out/track_loss_stream.txt)"
stop_fc
stop_candump
decode /out/link.log
decode /out/track_loss.log
echo "e2e: fault phases done; logs in /out"
