#!/bin/sh
# emulator_closed_loop, on the board: the fixture's encounters flown closed loop by acas-fc's
# advisories (sync mode); the host compares /out/report.json and /out/trace.csv with the x86
# evaluator's golden results.
. /guest/e2e_lib.sh
stream_fixture --closed-loop
echo "e2e: closed loop streamed"
