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
#   3. the sensor emulator (policy restart, the default), killed twice mid-burn: each time
#      restarted with --resume, it answers the plant's replay of the truth after the flight
#      computer's last command, and the descent lands with the very end state of the same
#      scenario flown uninterrupted in process (ideal sensors: the restarted emulator's samples
#      are the killed one's); the recording's sensor streams have no gap, and the few samples
#      both emulators sent are the flight computer's only rejections;
#   4. the plant, the sensor emulator with `restart: {imu: fail}` and the flight computer (policy
#      fail): the run ends failed naming the dead service, exit 3, and the monitor's recording is
#      complete.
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

# 2. the monitor with the restart policy fail; 3. the sensor emulator restarted twice, and its
# uninterrupted reference in process; 4. the others (policy fail)
scenario monitor-fail 100 monitor 'restart:
  monitor: fail
'
scenario imu-restart 300 imu '  - {type: kill_service, service: imu, t_s: 600}
'
scenario imu-fail 100 imu 'restart:
  imu: fail
'
sed -e "s|^flight: ../flight/|flight: $SRC/deploy/flight/|" "$SRC/deploy/scenarios/nominal.yaml" > "$WORK/reference.yaml"
timeout 300 "$BIN/lunar-bench" run "$WORK/reference.yaml" --inprocess --quiet --out "$WORK/reference" \
  --json "$WORK/reference.json" > "$WORK/reference.log" 2>&1 &
reference=$!
# The five fly at once, each on its own domain, beside the reference: the imu restart is a whole
# descent; of each of the four others, most is the wait of the services that wrote to the dead one
# for its participant's lease to run out (10 s) before they leave, not CPU. All are waited for
# before any is judged, so none is left running when one fails (each is bounded by its timeout of
# 300 s).
pids=()
i=0
for svc in monitor-fail imu-restart plant imu-fail guidance; do
  [ -f "$WORK/$svc.yaml" ] || scenario "$svc" 100 "$svc"
  i=$((i + 1))
  fly_at "$svc" "$(pick_domain $((17 + i)))" &
  pids+=($!)
done
wait "${pids[@]}"
wait "$reference" || { cat "$WORK/reference.log"; fail "the uninterrupted reference (in process) did not land"; }

# 3. the sensor emulator, killed at 300 s and 600 s of the braking burn
fly_checked imu-restart
[ "$rc" = 0 ] || { cat "$WORK/imu-restart.log"; fail "imu restart: exit $rc (0 expected)"; }
D=$WORK/imu-restart/out
[ "$(grep -c "lunar-imu (pid [0-9]*) died with exit code 137 (signal 9).*restarted as pid.*resuming from the plant's replay" \
  "$WORK/imu-restart.log")" = 2 ] || fail "the two deaths and restarts are not in the log: $(grep -i imu "$WORK/imu-restart.log")"
[ "$(grep -c "a restarted sensor emulator joined: replayed [1-9][0-9]* truth samples" "$D/logs/plant.log")" = 2 ] ||
  fail "the plant did not replay twice: $(grep -i replay "$D/logs/plant.log")"
[ "$(grep -c "resuming at the plant's truth seq" "$D/logs/imu.log")" = 2 ] ||
  fail "the emulator did not resume twice: $(grep -i resum "$D/logs/imu.log")"
"$BIN/lunar-monitor" export "$D/recording.mcap" --topic lunar/GuidanceStatus --csv "$WORK/imu-status.csv" ||
  fail "no GuidanceStatus exported from the imu restart's recording"
/usr/bin/python3 - "$WORK/imu-restart/run.json" "$WORK/reference.json" "$D/digest.json" "$WORK/imu-status.csv" <<'PY' ||
import csv, json, sys
run, ref, digest = (json.load(open(p)) for p in sys.argv[1:4])
assert run["verdict"] == "landed", run["verdict"]
deaths = run["service_deaths"]
assert [d["service"] for d in deaths] == ["imu", "imu"] and all(d["action"] == "restarted" for d in deaths), deaths
assert all(0 <= d["detected_after_s"] < 1.0 and d["new_pid"] > 0 for d in deaths), deaths
assert 300 <= deaths[0]["sim_time_s"] < 400 and 600 <= deaths[1]["sim_time_s"] < 700, deaths
assert deaths[1]["pid"] == deaths[0]["new_pid"], deaths  # the second kill hit the restarted one
# the descent went on as if nothing happened: the uninterrupted run's end state, to the bit
assert run["end"] == ref["end"], (run["end"], ref["end"])
streams = digest["streams"]
overlap = 0
for topic in ("ImuSample", "AltimeterSample", "VelocimeterSample"):
    st = streams[f"lunar/{topic}/imu"]
    assert st["first_seq"] == 1 and st["gaps"] == 0, (topic, st)
    overlap += st["out_of_order"]  # sent by the killed emulator and again by the restarted one
rows = list(csv.DictReader(open(sys.argv[4])))
rejected = int(rows[-1]["rejected_samples"])
# each restart repeats at most what the killed one sent after the last command: one guidance
# period (4 IMU samples, an altimeter and a velocimeter sample)
assert rejected <= overlap <= 12, (rejected, overlap)
print(f"imu killed at sim t = {deaths[0]['sim_time_s']:.1f} s and {deaths[1]['sim_time_s']:.1f} s, seen "
      f"{deaths[0]['detected_after_s'] * 1e3:.0f} and {deaths[1]['detected_after_s'] * 1e3:.0f} ms after the SIGKILL; "
      f"landed with the uninterrupted end state; {overlap} samples sent twice, {rejected} rejected by the flight computer")
PY
  fail "imu restart"
pass "sensor emulator killed twice mid-burn: resumed from the plant's replay, landed as uninterrupted: $(tail -1 "$WORK/imu-restart.log")"

for svc in monitor-fail plant imu-fail guidance; do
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
