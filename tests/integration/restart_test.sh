#!/usr/bin/env bash
# GIVEN lockstep flights of the nominal descent with a kill_service fault (the bench sends SIGKILL
# to the service once the truth reaches t_s) WHEN the service dies mid-run THEN the bench sees it
# within a second, names it in its log and in summary.json (service_deaths), and applies the
# scenario's restart policy:
#   1. the monitor (policy restart, the default) is restarted and records a new segment,
#      OUT/recording-1.mcap; the descent goes on and lands; the first segment, cut short by the
#      kill, still reads up to its last chunk, the truth's sequence numbers in it run from 1 with
#      no gap, the second segment's start after them with no gap to touchdown, and what neither
#      holds (the samples written while no recorder ran) is counted;
#   2. the monitor with `restart: {monitor: fail}`: the run ends failed naming it, exit 3;
#   3. the plant, the sensor emulator and the flight computer (policy fail): the run ends failed
#      naming the dead service, exit 3, and the monitor's recording is complete.
# Nothing is left running after any of them.
#   tests/integration/restart_test.sh BIN_DIR WORK SOURCE_DIR
source "$(dirname "$0")/lib.sh"
BIN=$1
WORK=$2
SRC=$3
rm -rf "$WORK" && mkdir -p "$WORK"
domain=$(pick_domain 17)

# scenario NAME T_S SERVICE [EXTRA-YAML]: the nominal descent with SERVICE killed at T_S
scenario() {
  sed -e "s|^flight: ../flight/|flight: $SRC/deploy/flight/|" -e "s/^name: nominal/name: $1/" \
    "$SRC/deploy/scenarios/nominal.yaml" > "$WORK/$1.yaml"
  printf 'faults:\n  - {type: kill_service, service: %s, t_s: %s}\n%s' "$3" "$2" "${4:-}" >> "$WORK/$1.yaml"
}

# fly_at NAME DOMAIN: flies NAME on DOMAIN, its exit code in $WORK/NAME.rc, output in $WORK/NAME/
fly_at() {
  local code=0
  timeout 300 "$BIN/lunar-bench" run "$WORK/$1.yaml" --lockstep --quiet --no-live --domain "$2" \
    --out "$WORK/$1/out" --json "$WORK/$1/run.json" > "$WORK/$1.log" 2>&1 || code=$?
  echo "$code" > "$WORK/$1.rc"
}
# fly NAME: fly_at on the test's domain, then fly_checked
fly() {
  fly_at "$1" "$domain"
  fly_checked "$1"
}
# fly_checked NAME: exit code of fly_at in $rc; a summary was written; none of the run's processes is left
fly_checked() {
  rc=$(cat "$WORK/$1.rc")
  [ -s "$WORK/$1/run.json" ] || { cat "$WORK/$1.log"; fail "$1: no summary (exit $rc)"; }
  assert_all_gone $(pids_of "$WORK/$1/run.json") \
    $(json "$WORK/$1/run.json" "' '.join(str(d['new_pid']) for d in j['service_deaths'] if d['new_pid'])")
}

# 1. the monitor, restarted
scenario monitor-restart 300 monitor
fly monitor-restart
[ "$rc" = 0 ] || { cat "$WORK/monitor-restart.log"; fail "monitor restart: exit $rc (0 expected)"; }
D=$WORK/monitor-restart/out
grep -q "fault kill_service: SIGKILL to lunar-monitor" "$WORK/monitor-restart.log" || fail "the kill is not in the log"
grep -q "lunar-monitor (pid [0-9]*) died with exit code 137 (signal 9).*restarted as pid" "$WORK/monitor-restart.log" ||
  fail "the death and restart are not in the log: $(grep -i monitor "$WORK/monitor-restart.log" | head -5)"
"$BIN/lunar-monitor" info --json "$D/recording.mcap" > "$WORK/seg0.json" 2> "$WORK/seg0.err" || true
"$BIN/lunar-monitor" info --json "$D/recording-1.mcap" > "$WORK/seg1.json" ||
  fail "the second segment does not read: $(cat "$WORK/seg1.json")"
for g in 0 1; do
  f=$D/recording.mcap
  [ "$g" = 1 ] && f=$D/recording-1.mcap
  "$BIN/lunar-monitor" export "$f" --topic lunar/TruthState --csv "$WORK/truth$g.csv" 2> "$WORK/export$g.err" || true
  [ -s "$WORK/truth$g.csv" ] || fail "segment $g: no TruthState exported: $(cat "$WORK/export$g.err")"
done
/usr/bin/python3 - "$WORK/monitor-restart/run.json" "$WORK/seg0.json" "$WORK/seg1.json" "$WORK/truth0.csv" \
  "$WORK/truth1.csv" "$D/digest-1.json" <<'PY' || fail "monitor restart"
import csv, json, sys
run, seg0, seg1 = (json.load(open(p)) for p in sys.argv[1:4])
digest1 = json.load(open(sys.argv[6]))
assert run["verdict"] == "landed", run["verdict"]
deaths = run["service_deaths"]
assert len(deaths) == 1, deaths
d = deaths[0]
assert d["service"] == "monitor" and d["exit_code"] == 137 and d["signal"] == 9 and d["action"] == "restarted", d
assert d["segment"] == 1 and d["new_pid"] > 0 and d["new_pid"] != d["pid"], d
assert d["detected_after_s"] is not None and 0 <= d["detected_after_s"] < 1.0, d
assert 300 <= d["sim_time_s"] < 400, d  # killed at the first truth progress at or after t_s
segs = run["recording_segments"]
assert [s["segment"] for s in segs] == [0, 1], segs
assert not segs[0]["complete"] and segs[1]["complete"] and segs[1]["gaps"] == 0, segs
assert run["gaps"] == 0 and run["samples"] == segs[1]["samples"], (run["gaps"], run["samples"])
# the first segment: cut short by the kill, read up to its last chunk
assert seg0["state"] == "cut short" and seg0["messages"] > 0, (seg0["state"], seg0["messages"])
assert seg1["state"] == "complete" and seg1["metadata"]["lunar_run"]["segment"] == "1", seg1["state"]
# the truth's sequence: 1.. in the first segment, on after it in the second, no gap in either
def seqs(path):
    return [int(r["header.seq"]) for r in csv.DictReader(open(path))]
s0, s1 = seqs(sys.argv[4]), seqs(sys.argv[5])
assert s0[0] == 1 and s0 == list(range(1, len(s0) + 1)), (s0[:3], s0[-3:])
assert s1[0] > s0[-1] and s1 == list(range(s1[0], s1[0] + len(s1))), (s0[-1], s1[:3])
truth = next(v for k, v in digest1["streams"].items() if k.startswith("lunar/TruthState"))
assert truth["first_seq"] == s1[0] and truth["before_first"] == s1[0] - 1 and truth["gaps"] == 0, truth
lost = s1[0] - s0[-1] - 1
print(f"monitor killed at sim t = {d['sim_time_s']:.1f} s, seen {d['detected_after_s'] * 1e3:.0f} ms after the SIGKILL; "
      f"segment 0: {seg0['messages']} messages (cut short), segment 1: {seg1['messages']} (complete); "
      f"truth samples 1..{s0[-1]} then {s1[0]}..{s1[-1]}: {lost} written while no recorder ran")
PY
pass "monitor killed mid-run: restarted, a second segment, landed: $(tail -1 "$WORK/monitor-restart.log")"

# 2. the monitor with the restart policy fail; 3. the others (policy fail)
scenario monitor-fail 100 monitor 'restart:
  monitor: fail
'
# The four fly at once, each on its own domain: most of such a run is the wait of the services that
# wrote to the dead one for its participant's lease to run out (10 s) before they leave, not CPU.
# All four are waited for before any is judged, so none is left running when one fails (each is
# bounded by its timeout of 300 s).
pids=()
i=0
for svc in monitor-fail plant imu guidance; do
  [ "$svc" = monitor-fail ] || scenario "$svc" 100 "$svc"
  i=$((i + 1))
  fly_at "$svc" "$(pick_domain $((17 + i)))" &
  pids+=($!)
done
wait "${pids[@]}"
for svc in monitor-fail plant imu guidance; do
  name=$svc
  victim=${svc%-fail}
  fly_checked "$name"
  [ "$rc" = 3 ] || { cat "$WORK/$name.log"; fail "$name: exit $rc (3 expected)"; }
  /usr/bin/python3 - "$WORK/$name/run.json" "$victim" <<'PY' || fail "$name killed"
import json, sys
run, victim = json.load(open(sys.argv[1])), sys.argv[2]
assert run["verdict"] == "failed", run["verdict"]
assert run["message"].startswith(f"lunar-{victim} (pid ") and "died with exit code 137 (signal 9)" in run["message"], run["message"]
d = run["service_deaths"]
assert len(d) == 1 and d[0]["service"] == victim and d[0]["action"] == "failed", d
assert 0 <= d[0]["detected_after_s"] < 1.0, d
print(f"{victim}: seen {d[0]['detected_after_s'] * 1e3:.0f} ms after the SIGKILL: {run['message']}")
PY
  if [ "$victim" != monitor ]; then
    "$BIN/lunar-monitor" info "$WORK/$name/out/recording.mcap" > "$WORK/$name-info.txt" 2>&1 ||
      fail "$name: the recording does not read: $(tail -3 "$WORK/$name-info.txt")"
    grep -q "^state *complete" "$WORK/$name-info.txt" || fail "$name: the recording is not complete"
  fi
  pass "$victim killed mid-run (policy fail): $(json "$WORK/$name/run.json" "j['message']")"
done
