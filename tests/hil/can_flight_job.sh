#!/bin/sh
# hil: the terminal descent (tests/hil/scenarios/terminal.yaml) flown to touchdown with the
# guidance board's emulator on real SocketCAN (vcan0 in the VM, deploy/vm/), lunar-can-bridge
# standing in for lunar-guidance. The touchdown must equal the DDS-only run's (LUNAR_HIL_REF,
# flown on the host) within the CAN quantisation bound, on a clean bus: no E2E error, no cycle
# held, every frame in the candump log (tests/hil/check_can_flight.py). A passive DDS probe
# (lunar-dds-probe) records discovery meanwhile: the bridge, standing in for lunar-guidance, must
# have exactly a flight computer's readers and none of the truth (tests/integration/reader_set.py).
# Environment: LUNAR_BIN_DIR, LUNAR_BUILD_DIR (the probe), LUNAR_SOURCE_DIR, LUNAR_HIL_REF.
# The guest's clocks are not to be trusted on a loaded host (under TCG they jump when the host
# starves the VM): every wall-clock bound of the bench is set far out here, and lockstep does
# not hold or drop anything on wall time (lunar-can-bridge's defaults).
set -u
# shellcheck source=SCRIPTDIR/../../deploy/vm/vmlib.sh
. "$VM_LIB"
B=$LUNAR_BIN_DIR
S=$LUNAR_SOURCE_DIR
O=$VM_OUT
probe() {
  "$LUNAR_BUILD_DIR/bin/lunar-dds-probe" --domain 7 --profiles "$S/deploy/profiles/lunar.xml" --duration-s 3000 \
    --out "$O/discovery.jsonl" 2> "$O/probe.err" &
  PROBE=$!
  for _ in $(seq 600); do grep -q "listening on domain" "$O/probe.err" 2> /dev/null && return 0; sleep 0.1; done
  cat "$O/probe.err"
  return 1
}
vm_check "a DDS discovery probe listens on the run's domain" probe
fly() {
  "$B/lunar-bench" run "$S/tests/hil/scenarios/terminal.yaml" --guidance can:vcan0 --board-emu --bin-dir "$B" \
    --profiles "$S/deploy/profiles/lunar.xml" --out "$O/can" --json "$O/can.json" --quiet --domain 7 \
    --timeout-s 3000 --discovery-timeout-s 300 --lockstep-timeout-s 300 --heartbeat-timeout-s 120 > "$O/bench.log" 2>&1
}
vm_check "terminal descent over CAN (bridge and board emulator on vcan0) lands" fly
tail -20 "$O/bench.log"
vm_check "touchdown within the CAN bound of the DDS-only run; clean bus" python3 "$S/tests/hil/check_can_flight.py" \
  landing --ref "$LUNAR_HIL_REF" --run "$O/can.json" --out "$O/can" --iface vcan0
stop_probe() {
  kill -TERM "$PROBE"
  wait "$PROBE"
}
vm_check "the probe stopped cleanly" stop_probe
vm_check "the bridge's DDS readers are a flight computer's, none of the truth" python3 \
  "$S/tests/integration/reader_set.py" "$O/discovery.jsonl" "$O/can.json" can-bridge
vm_done
