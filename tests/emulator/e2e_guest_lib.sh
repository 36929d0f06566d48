# Shared by the end-to-end guest scripts (tests/emulator/*_guest.sh): busybox sh on the emulated
# board, which has acas-fc, acas and the fixture (tests/data/e2e) under /guest.
# shellcheck shell=sh
DATA=/guest/data
FC_PID=
DUMP_PID=

fail() {
  echo "e2e: $*" >&2
  exit 1
}

# start_fc MODE BLOB LOG: acas-fc on vcan0 with the fixture's public key, its stderr in LOG.
start_fc() {
  /guest/acas-fc --can vcan0 --mode "$1" --blob "$2" --pubkey "${DATA}/signer.pub" 2>>"$3" &
  FC_PID=$!
}

# SIGTERM is acas-fc's normal stop: exit status 0.
stop_fc() {
  kill "${FC_PID}" || fail "acas-fc (pid ${FC_PID}) was no longer running"
  wait "${FC_PID}" || fail "acas-fc exited with status $? on SIGTERM"
}

# start_candump LOG: candump -L of vcan0 into LOG, returning once it is listening: an 11-bit
# marker frame, which the flight computer's filters never let through, is sent until it is
# logged (bounded: 100 tries, 10 s).
start_candump() {
  candump -L vcan0 >"$1" &
  DUMP_PID=$!
  tries=0
  while [ ! -s "$1" ]; do
    tries=$((tries + 1))
    [ "${tries}" -le 100 ] || fail "candump logged nothing after 100 marker frames"
    cansend vcan0 7FF#00 || fail "cansend on vcan0 failed"
    sleep 0.1
  done
}

stop_candump() {
  kill "${DUMP_PID}" 2>/dev/null
  wait "${DUMP_PID}" 2>/dev/null
  return 0
}

# wait_for_frame LOG ID: until a frame with identifier ID (8 hex digits) is in LOG (10 s bound).
wait_for_frame() {
  tries=0
  until grep -q " $2#" "$1"; do
    tries=$((tries + 1))
    [ "${tries}" -le 100 ] || fail "no frame $2 in $1 within 10 s"
    sleep 0.1
  done
}

# decode LOG: the log decoded by the board's own acas (the aarch64 codec) next to it, as .txt.
decode() {
  /guest/acas decode "$1" >"${1%.log}.txt" || fail "acas decode $1 failed"
}

# stream_fixture BLOB PREFIX [--closed-loop]: acas-fc in sync mode with the fixture's BLOB
# (policy, policy-lookahead) and the streamer playing the fixture's encounters to it; trace,
# report and both programs' output to /out, each file's name starting with PREFIX.
stream_fixture() {
  blob=$1
  prefix=$2
  shift 2
  start_fc sync "${DATA}/${blob}.blob" "/out/${prefix}acas-fc.log"
  /guest/acas stream --can vcan0 --encounters "${DATA}/encounters.enc" --mode sync "$@" --quiet \
    --trace "/out/${prefix}trace.csv" --report "/out/${prefix}report.json" \
    >"/out/${prefix}stream.txt" 2>&1
  status=$?
  stop_fc
  cat "/out/${prefix}stream.txt"
  [ "${status}" -eq 0 ] || fail "acas stream ${blob} exited with status ${status}"
}
