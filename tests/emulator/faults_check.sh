#!/usr/bin/env bash
# Host side of emulator_faults: reads the board's bus logs as the board's acas decoded them
# (faults_guest.sh has the phases) and checks what an integrator expects of the unit: a
# corrupted blob is refused and said so, with no advisory ever; corrupted and repeated frames
# are counted and change nothing else; a lost interface is survived; a lost track is coasted,
# dropped and reported while the unit goes on advising, with the heartbeat at 1 Hz throughout.
set -euo pipefail
. "$(dirname "$0")/e2e_check_lib.sh"

# accepted FILE MESSAGE [PAGE]: the frames a receiver accepts, of one message (STATUS: one page).
accepted() {
  if [ $# -gt 2 ]; then
    grep -E "  $2 Counter=[0-9]+ Page=$3 " "$1" || true
  else
    grep -E "  $2 Counter=" "$1" || true
  fi
}
# value NAME: the signal's value in each line of stdin (quotes kept for text).
value() { sed -n "s/.* $1=\(\"[^\"]*\"\|[^ ]*\).*/\1/p"; }
stamp() { sed 's/^(\([0-9.]*\)).*/\1/'; }
count() { grep -c . || true; }
# signals: the decoded part of each line of stdin (from the message name on; Counter dropped).
signals() { sed 's/^[^ ]* [^ ]* [^ ]*  //; s/ Counter=[0-9]*//'; }

# --- 1: one flipped bit ---------------------------------------------------------------------------
log=${out}/blob_fault.txt
[ -f "${log}" ] || fail "the board wrote no ${log}"
modes=$(accepted "${log}" STATUS 0 | signals | sed 's/ Cycle=.*//' | sort -u)
[ "$(accepted "${log}" STATUS 0 | count)" -ge 2 ] || fail "fewer than two heartbeats from the unit with the corrupted blob (${log})"
[ "${modes}" = 'STATUS Page=0 Mode="FAULT" Reason="blob rejected"' ] ||
  fail "with one bit of the blob flipped, STATUS said: ${modes}"
blob_status=$(accepted "${log}" STATUS 2 | value BlobStatus | sort -u)
[ -n "${blob_status}" ] && [ "${blob_status}" != '"ok"' ] || fail "STATUS page 2 blob status: '${blob_status}'"
[ "$(accepted "${log}" ADVISORY | count)" -eq 0 ] && [ "$(grep -c ' 0AC50010#' "${log}" || true)" -eq 0 ] ||
  fail "a unit with a corrupted blob sent ADVISORY frames"
grep -q '"mode": "FAULT"' "${out}/blob_fault_report.json" && grep -q '"reason": "blob rejected"' "${out}/blob_fault_report.json" ||
  fail "the streamer did not report the unit's FAULT (blob rejected): ${out}/blob_fault_report.json"
echo "${check}: flipped bit ($(cat "${out}/flip.txt")): FAULT, blob rejected (${blob_status}), no ADVISORY"

# --- 2: bad CRC and bad counter -----------------------------------------------------------------
log=${out}/bad_frames.txt
[ -f "${log}" ] || fail "the board wrote no ${log}"
grep -q '  SYNC rejected: CRC mismatch' "${log}" || fail "the bad-CRC SYNC is not in ${log} as such"
grep -q '  SYNC rejected: counter repeated' "${log}" || fail "the repeated-counter SYNC is not in ${log} as such"
advisories=$(accepted "${log}" ADVISORY | signals | sed 's/ VerticalSense.*//')
[ "${advisories}" = "$(printf 'ADVISORY Cycle=1 cycle Action=4 ActionName="COC"\nADVISORY Cycle=2 cycle Action=4 ActionName="COC"')" ] ||
  fail "expected ADVISORY COC for the good SYNCs 1 and 2 and none for the bad ones; got: ${advisories}"
for c in 1 2; do
  accepted "${log}" STATUS 0 | grep -q "Mode=\"ARMED\" Reason=\"none\" Cycle=${c} " ||
    fail "no STATUS ARMED for cycle ${c}"
done
# The STATUS pages just before the bad frames and at the end: only the two counters moved.
split=$(grep -n '  SYNC rejected: CRC mismatch' "${log}" | head -n 1 | cut -d: -f1)
before=$(head -n "${split}" "${log}")
for page in 3 4 5 6 7; do
  b=$(echo "${before}" | accepted /dev/stdin STATUS "${page}" | tail -n 1 | signals)
  a=$(accepted "${log}" STATUS "${page}" | tail -n 1 | signals)
  [ -n "${b}" ] && [ -n "${a}" ] || fail "no STATUS page ${page} before and after the bad frames"
  if [ "${page}" = 4 ]; then
    [ "${b}" = "STATUS Page=4 RejectedCrc=0 frames RejectedCounter=0 frames RejectedRange=0 frames" ] ||
      fail "before the bad frames: ${b}"
    [ "${a}" = "STATUS Page=4 RejectedCrc=1 frames RejectedCounter=1 frames RejectedRange=0 frames" ] ||
      fail "after one bad CRC and one repeated counter: ${a}"
  else
    [ "${a}" = "${b}" ] || fail "STATUS page ${page} changed with the bad frames: '${b}' -> '${a}'"
  fi
done
echo "${check}: bad CRC and repeated counter: counted (RejectedCrc 1, RejectedCounter 1), no cycle run, nothing else changed"

# --- 3: the interface down and up ---------------------------------------------------------------
fclog=${out}/acas-fc-realtime.log
grep -q 'link lost' "${fclog}" && grep -q 'link up' "${fclog}" ||
  fail "acas-fc did not log the link lost and back: $(cat "${fclog}")"
# The heartbeat pauses while the interface is down (nothing can be sent) and comes back.
beats=$(cat "${out}/link.txt" "${out}/track_loss.txt" | accepted /dev/stdin STATUS 0 | stamp | sort -u)
gaps=$(echo "${beats}" | awk 'NR > 1 && $1 - prev > 1.5 { printf "%.1f\n", $1 - prev } { prev = $1 }')
[ "$(echo "${gaps}" | count)" -eq 1 ] && awk -v g="${gaps}" 'BEGIN { exit !(g >= 2.5) }' ||
  fail "expected one pause of the heartbeat of at least 2.5 s (vcan0 down for 3 s), got: ${gaps:-none}"
tx=$(accepted "${out}/track_loss.txt" STATUS 7 | head -n 1 | value TxFailures)
[ "${tx:-0}" -gt 0 ] || fail "after the interface came back, STATUS TxFailures is '${tx}' (the pages it could not send)"
echo "${check}: vcan0 down 3 s: heartbeat paused ${gaps} s, ${tx} frames counted as not sent, link back"

# --- 4: a track that stops (and the recovery after phase 3) -------------------------------------
log=${out}/track_loss.txt
grep -q '"complete": true' "${out}/track_loss_report.json" || fail "the real-time stream did not complete: ${out}/track_loss_report.json"
page0=$(accepted "${log}" STATUS 0)
spacing=$(echo "${page0}" | stamp | awk 'NR > 1 { d = $1 - prev; if (d < 0.8 || d > 1.2) printf "%.3f ", d } { prev = $1 }')
[ -z "${spacing}" ] || fail "heartbeat spacing outside 0.8-1.2 s: ${spacing}"
echo "${page0}" | grep -q 'Mode="ARMED"' && accepted "${log}" ADVISORY | grep -q ' ThreatId=0$' ||
  fail "after vcan0 came back the unit did not return to ARMED advising on the track"
last_update=$(accepted "${log}" INTRUDER_VERT | tail -n 1 | stamp)
[ -n "${last_update}" ] || fail "no intruder track update in ${log}"
# Page 0 after the last update: the cycle that used it, then the track coasts (ActiveTracks=1)
# for the coast time, is dropped (DEGRADED, track dropped, ActiveTracks=0) and the unit goes on
# advising; ARMED again after the hold.
after=$(echo "${page0}" | awk -v t="${last_update}" '{ s = substr($1, 2, length($1) - 2) } s > t')
coasted=$(echo "${after}" | tail -n +2 | sed '/Reason="track dropped"/,$d' | grep -c 'ActiveTracks=1' || true)
dropped=$(echo "${after}" | grep 'Mode="DEGRADED" Reason="track dropped"' | head -n 1 || true)
[ -n "${dropped}" ] || fail "no STATUS DEGRADED (track dropped) after the track stopped"
[ "$(echo "${dropped}" | value ActiveTracks)" = 0 ] || fail "the dropped track is still counted: ${dropped}"
[ "${coasted}" -eq 3 ] || fail "the track coasted ${coasted} cycles before it was dropped (coast time 3)"
t_drop=$(echo "${dropped}" | stamp)
held=$(echo "${page0}" | grep -c 'Reason="track dropped"' || true)
echo "${after}" | sed -n '/Reason="track dropped"/,$p' | grep -q 'Mode="ARMED"' ||
  fail "the unit was not ARMED again after the DEGRADED hold"
while_degraded=$(accepted "${log}" ADVISORY | awk -v t="${t_drop}" '{ s = substr($1, 2, length($1) - 2) } s >= t' | grep -c ' ThreatId=255$' || true)
[ "${while_degraded}" -gt 0 ] || fail "no advisory while DEGRADED (the unit must go on advising)"
[ "$(accepted "${log}" STATUS 3 | tail -n 1 | value TracksDropped)" = 1 ] || fail "STATUS TracksDropped is not 1"
echo "${check}: track stopped: coasted 3 cycles, dropped, DEGRADED (track dropped) ${held} heartbeats while advising, ARMED again; heartbeat 0.8-1.2 s apart ($(echo "${page0}" | count) beats)"
