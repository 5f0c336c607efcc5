#!/bin/sh
# hil: the terminal descent (tests/hil/scenarios/terminal.yaml) flown to touchdown over the CAN FD
# variant of the message set (hil/dbc/lunar_hil_fd.dbc: 12-byte FD frames with bit-rate switch,
# CRC-16) on vcan0 (MTU 72), the bridge and the board emulator both with --fd. The same signals as
# classic CAN, so the touchdown must equal the DDS-only run's (LUNAR_HIL_REF) within the same CAN
# quantisation bound, on a clean bus, every frame in the candump log an FD frame
# (tests/hil/check_can_flight.py landing --fd).
# Environment: LUNAR_BIN_DIR, LUNAR_SOURCE_DIR, LUNAR_HIL_REF. Wall-clock bounds as in can_flight_job.sh.
set -u
# shellcheck source=SCRIPTDIR/../../deploy/vm/vmlib.sh
. "$VM_LIB"
B=$LUNAR_BIN_DIR
S=$LUNAR_SOURCE_DIR
O=$VM_OUT
fly() {
  "$B/lunar-bench" run "$S/tests/hil/scenarios/terminal.yaml" --guidance can:vcan0 --board-emu --can-fd \
    --bin-dir "$B" --profiles "$S/deploy/profiles/lunar.xml" --out "$O/can" --json "$O/can.json" --quiet --domain 9 \
    --timeout-s 3000 --discovery-timeout-s 300 --lockstep-timeout-s 300 --heartbeat-timeout-s 120 > "$O/bench.log" 2>&1
}
vm_check "terminal descent over CAN FD (bridge and board emulator with --fd on vcan0) lands" fly
tail -20 "$O/bench.log"
vm_check "touchdown within the CAN bound of the DDS-only run; clean bus; FD frames only" python3 \
  "$S/tests/hil/check_can_flight.py" landing --fd --ref "$LUNAR_HIL_REF" --run "$O/can.json" --out "$O/can" --iface vcan0
vm_done
