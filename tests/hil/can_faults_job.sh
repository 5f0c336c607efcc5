#!/bin/sh
# hil: faults on a real CAN path. The first 25 s of the terminal descent
# (tests/hil/scenarios/terminal-faults.yaml) with the bridge on vcan0 and the board emulator on
# vcan1, joined by the project's fault gateway (lunar-can-gateway: cangw cannot drop or delay):
#   - a short loss: IMU frames 250..251 of both IMU ids to the board (2 samples at 25 Hz: 80 ms
#     without IMU data at t = 10 s, less than the guidance's 100 ms IMU watchdog): ridden through;
#   - a long loss: IMU frames 350..399 (50 samples, 2 s from t = 14 s): safe mode;
#   - corruption: cangw, not the gateway, carries the VelocimeterZ frames (0x052) to the board,
#     with a data bit flipped.
# The board's E2E counts must match the injected faults exactly (tests/hil/check_can_flight.py).
# Environment: LUNAR_BIN_DIR, LUNAR_SOURCE_DIR.
# The guest's clocks are not to be trusted on a loaded host (under TCG they jump when the host
# starves the VM): every wall-clock bound of the bench is set far out here, and lockstep does
# not hold or drop anything on wall time (lunar-can-bridge's defaults).
set -u
# shellcheck source=SCRIPTDIR/../../deploy/vm/vmlib.sh
. "$VM_LIB"
B=$LUNAR_BIN_DIR
S=$LUNAR_SOURCE_DIR
O=$VM_OUT
cangw -A -s vcan0 -d vcan1 -e -f 052:7FF -m XOR:D:0.0.0000001000000000
before=$(vm_rx_count vcan1)
"$B/lunar-can-gateway" --a vcan0 --b vcan1 --drop 0x052 --drop '0x040,0x041@frames:250-251@a2b' \
  --drop '0x040,0x041@frames:350-399@a2b' --stats "$O/gateway.json" > "$O/gateway.log" 2>&1 &
GW=$!
vm_wait_rx vcan1 "$before" 30
fly() {
  "$B/lunar-bench" run "$S/tests/hil/scenarios/terminal-faults.yaml" --guidance can:vcan0 --board-emu \
    --board-can vcan1 --bin-dir "$B" --profiles "$S/deploy/profiles/lunar.xml" --out "$O/can" --json "$O/can.json" \
    --quiet --domain 8 --timeout-s 3000 --discovery-timeout-s 300 --lockstep-timeout-s 300 --heartbeat-timeout-s 120 > "$O/bench.log" 2>&1
}
vm_check "20 s over CAN through the fault gateway (no touchdown expected)" fly
tail -20 "$O/bench.log"
cangw -L > "$O/cangw.txt" 2>&1
kill -TERM "$GW"
wait "$GW"
vm_check "E2E counts equal the injected faults; ride-through then safe mode" python3 "$S/tests/hil/check_can_flight.py" \
  faults --run "$O/can.json" --out "$O/can" --iface vcan0 --gateway "$O/gateway.json" --cangw "$O/cangw.txt"
vm_done
