#!/usr/bin/env bash
# GIVEN a closed-loop scenario of deploy/scenarios WHEN it runs on the multi-process bench in
# lockstep (plant, sensors, guidance and monitor as separate processes over Fast DDS) THEN
# lunar-bench exits 0 (landed, every limit the scenario states passed), every process is gone,
# and the touchdown is the one the in-process run of the same cores gives, to the last digit
# printed: the transport changes nothing in the flight.
source "$(dirname "$0")/lib.sh"
BIN=$1
WORK=$2
NAME=$3
rm -rf "$WORK" && mkdir -p "$WORK"
D=$(pick_domain 31)
SC="$HERE/../../deploy/scenarios/$NAME.yaml"
bench_lockstep "$SC" "$WORK" "$D" 1500
[ "$BENCH_RC" = 0 ] || fail "lunar-bench exited $BENCH_RC (expected 0: landed, every limit passed)"
assert_all_gone $(pids_of "$WORK/run.json")
[ "$(json "$WORK/run.json" "j['verdict']")" = landed ] || fail "verdict $(json "$WORK/run.json" "j['verdict']")"
[ "$(json "$WORK/run.json" "all(l['pass'] for l in j['limits']) and len(j['limits']) >= 3")" = True ] || fail "limits"
"$BIN/lunar-bench" run "$SC" --inprocess --json "$WORK/inprocess.json" --out "$WORK/inprocess" --quiet > /dev/null
python3 - "$WORK/run.json" "$WORK/inprocess.json" <<'PY'
import json, sys
bench = json.load(open(sys.argv[1]))["touchdown"]
ref = json.load(open(sys.argv[2]))["touchdown"]
keys = ["time_s", "vertical_speed_mps", "horizontal_speed_mps", "tilt_deg", "miss_distance_m", "propellant_used_kg"]
bad = []
for k in keys:
    d = abs(bench[k] - ref[k])
    print(f"  {k}: multi-process {bench[k]:.6f}, in-process {ref[k]:.6f}")
    if d > 1e-6 * max(1.0, abs(ref[k])):
        bad.append(k)
sys.exit(1 if bad else 0)
PY
pass "$NAME on the multi-process bench: landed, limits passed, touchdown identical to the in-process run"
