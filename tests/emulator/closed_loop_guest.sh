#!/bin/sh
# emulator_closed_loop, on the board: the fixture's encounters flown closed loop by acas-fc's
# advisories (sync mode), with the fixture's blob and with its look-ahead twin (the same network,
# exported with --lookahead 7); the host compares /out/report.json and /out/trace.csv, and their
# lookahead_ pair, with the x86 evaluator's golden results.
. /guest/e2e_lib.sh
stream_fixture policy "" --closed-loop
echo "e2e: closed loop streamed"
stream_fixture policy-lookahead lookahead_ --closed-loop
echo "e2e: closed loop with look-ahead streamed"
