#!/bin/sh
# emulator_open_loop, on the board: the fixture's encounters streamed open loop to acas-fc in
# sync mode; the host compares /out/trace.csv with the x86 evaluator's golden trace.
. /guest/e2e_lib.sh
stream_fixture policy ""
echo "e2e: open loop streamed"
