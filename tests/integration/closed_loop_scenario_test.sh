#!/usr/bin/env bash
# GIVEN a closed-loop scenario of deploy/scenarios WHEN it runs on the multi-process bench in
# lockstep (plant, sensors, guidance and monitor as separate processes over Fast DDS) THEN
# lunar-bench exits 0 (landed, every limit the scenario states passed), every process is gone,
# and the touchdown is the one the in-process run of the same cores gives, bit for bit (every
# field of the summary's touchdown, printed with 17 significant digits, equal): the transport
# changes nothing in the flight.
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
assert sorted(bench) == sorted(ref), (sorted(bench), sorted(ref))
bad = []
for k in sorted(ref):
    print(f"  {k}: multi-process {bench[k]!r}, in-process {ref[k]!r}")
    if bench[k] != ref[k]:
        bad.append(k)
if bad:
    print("  different:", bad)
sys.exit(1 if bad else 0)
PY
pass "$NAME on the multi-process bench: landed, limits passed, touchdown bit for bit the in-process run's"
