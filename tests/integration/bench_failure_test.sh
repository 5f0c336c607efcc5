#!/usr/bin/env bash
# Bad input exits 2 with one line naming the field; a service that dies or never appears is
# named, the run exits 3, and nothing is left running.
source "$(dirname "$0")/lib.sh"
BIN=$1
WORK=$2
rm -rf "$WORK" && mkdir -p "$WORK"
SC=$HERE/scenarios/short.yaml

# Bad scenario field.
sed -e 's/  isp_s: 320/  isp_s: -5/' -e "s|^flight: ../flight/|flight: $HERE/flight/|" "$SC" > "$WORK/bad.yaml"
rc=0; out=$("$BIN/lunar-bench" run "$WORK/bad.yaml" --quiet --out "$WORK/bad" 2>&1) || rc=$?
[ "$rc" = 2 ] || fail "bad scenario: exit $rc"
echo "$out" | grep -q "bad.yaml: vehicle.isp_s = -5: must be in (0, 10000]" || fail "bad scenario message: $out"
[ "$(echo "$out" | wc -l)" = 1 ] || fail "bad scenario: more than one line: $out"
pass "bad scenario: $out"

# Bad option.
rc=0; out=$("$BIN/lunar-bench" run "$SC" --domain 999 2>&1) || rc=$?
[ "$rc" = 2 ] || fail "bad --domain: exit $rc"
echo "$out" | grep -q -- "--domain" || fail "bad --domain message: $out"
pass "bad option: $(echo "$out" | head -1)"

# A missing profiles file, an output folder that cannot be made, a key that is not a name, a name
# that would leave out/: exit 2 and one line naming the input (issue 15: these exited 3).
check_bad() {  # check_bad WHAT EXPECTED-TEXT COMMAND...
  local what=$1 want=$2 rc=0 out
  shift 2
  out=$("$@" 2>&1) || rc=$?
  [ "$rc" = 2 ] || fail "$what: exit $rc: $out"
  echo "$out" | grep -qF -- "$want" || fail "$what: message: $out"
  [ "$(echo "$out" | wc -l)" = 1 ] || fail "$what: more than one line: $out"
  pass "$what: $out"
}
check_bad "missing --profiles" "DDS profiles $WORK/none.xml: cannot read the file" \
  "$BIN/lunar-bench" run "$SC" --quiet --no-live --domain "$(pick_domain 3)" --profiles "$WORK/none.xml" \
  --out "$WORK/np"
check_bad "unwritable --out" "--out /proc/lunar-out: cannot create or write it" \
  "$BIN/lunar-bench" run "$SC" --inprocess --quiet --out /proc/lunar-out
sed -e "s|^flight: ../flight/|flight: $HERE/flight/|" "$SC" > "$WORK/key.yaml"
printf '? [a, b]\n: 1\n' >> "$WORK/key.yaml"
check_bad "a key that is not a name" "key.yaml: <key at line $(($(wc -l < "$WORK/key.yaml") - 1))> = <a list>: a field's name must be a scalar" \
  "$BIN/lunar-bench" run "$WORK/key.yaml" --inprocess --quiet --out "$WORK/key"
sed -e "s|^flight: ../flight/|flight: $HERE/flight/|" -e 's|^name: .*|name: ../../evil|' "$SC" > "$WORK/name.yaml"
check_bad "a name with a path" "name.yaml: name = ../../evil: must be 1 to 80 letters" \
  "$BIN/lunar-bench" run "$WORK/name.yaml" --inprocess --quiet

# CAN options without a CAN flight computer: one line naming the option and what it needs, exit 2.
for opt in --board-emu --can-fd; do
  rc=0; out=$("$BIN/lunar-bench" run "$SC" "$opt" --quiet --out "$WORK/can-opt" 2>&1) || rc=$?
  [ "$rc" = 2 ] || fail "$opt without --guidance can:IFACE: exit $rc"
  [ "$out" = "lunar-bench: $opt: needs --guidance can:IFACE" ] || fail "$opt without a CAN flight computer: $out"
  pass "$opt alone: $out"
done

# A service that is killed mid-run.
mkdir -p "$WORK/bin-kill"
for s in plant guidance monitor; do ln -sf "$BIN/lunar-$s" "$WORK/bin-kill/lunar-$s"; done
cat > "$WORK/bin-kill/lunar-imu" <<SH
#!/usr/bin/env bash
"$BIN/lunar-imu" "\$@" &
child=\$!
sleep 4
kill -9 \$child
wait \$child
SH
chmod +x "$WORK/bin-kill/lunar-imu"
sed -e 's/^duration_s: 20/duration_s: 600/' -e "s|^flight: ../flight/|flight: $HERE/flight/|" "$SC" > "$WORK/long.yaml"
printf 'restart:\n  imu: fail  # (a killed sensor emulator is restarted by default: integration.restart)\n' >> "$WORK/long.yaml"
shm_before_kill=$(ls /dev/shm | sort)
rc=0
timeout 120 "$BIN/lunar-bench" run "$WORK/long.yaml" --quiet --domain "$(pick_domain 3)" --bin-dir "$WORK/bin-kill" \
  --out "$WORK/kill" --json "$WORK/kill.json" > "$WORK/kill.stdout" 2>&1 || rc=$?
cat "$WORK/kill.stdout"
[ "$rc" = 3 ] || fail "killed service: exit $rc"
[ "$(json "$WORK/kill.json" "j['verdict']")" = failed ] || fail "killed service: verdict"
json "$WORK/kill.json" "j['message']" | grep -q "lunar-imu" || fail "killed service not named: $(json "$WORK/kill.json" "j['message']")"
assert_all_gone $(pids_of "$WORK/kill.json")
left=$(orphan_shm "$shm_before_kill" "$(pick_domain 3)")
[ -z "$left" ] || fail "killed service: its shared memory was left behind: $left"
pass "killed service named: $(json "$WORK/kill.json" "j['message']"); its shared memory removed"

# A service that never shows up.
mkdir -p "$WORK/bin-missing"
for s in plant imu monitor; do ln -sf "$BIN/lunar-$s" "$WORK/bin-missing/lunar-$s"; done
printf '#!/bin/sh\nexec sleep 300\n' > "$WORK/bin-missing/lunar-guidance"
chmod +x "$WORK/bin-missing/lunar-guidance"
rc=0
timeout 120 "$BIN/lunar-bench" run "$SC" --quiet --domain "$(pick_domain 4)" --bin-dir "$WORK/bin-missing" \
  --discovery-timeout-s 4 --out "$WORK/missing" --json "$WORK/missing.json" > "$WORK/missing.stdout" 2>&1 || rc=$?
cat "$WORK/missing.stdout"
[ "$rc" = 3 ] || fail "missing service: exit $rc"
msg=$(json "$WORK/missing.json" "j['message']")
echo "$msg" | grep -q "discovery timed out" || fail "missing service message: $msg"
echo "$msg" | grep -q "guidance: no heartbeat" || fail "missing service not named: $msg"
assert_all_gone $(pids_of "$WORK/missing.json")
pass "missing service named: $msg"

# SIGINT to the bench mid-run: every service is stopped cleanly, no shared memory is left.
# Dead ports of its domain left by an earlier run (files no process uses) are removed first, and
# so is an earlier crash's segment.
D5=$(pick_domain 5)
stale=$((7400 + 250 * D5 + 13))
: > "/dev/shm/fastrtps_port$stale"
: > "/dev/shm/sem.fastrtps_port${stale}_mutex"
: > "/dev/shm/sem.fastrtps_port$((stale + 2))_mutex"
# and a segment an earlier crash left (no process maps it, unchanged for two minutes), of any domain
crashed="fastrtps_crashed_segment_$$"
: > "/dev/shm/$crashed"
touch -d '2 minutes ago' "/dev/shm/$crashed"
shm_before=$(ls /dev/shm | sort)
timeout 120 "$BIN/lunar-bench" run "$WORK/long.yaml" --quiet --domain "$(pick_domain 5)" \
  --out "$WORK/int" --json "$WORK/int.json" > "$WORK/int.stdout" 2>&1 &
bench=$!
for _ in $(seq 600); do grep -q "run started" "$WORK/int/logs/plant.log" 2>/dev/null && break; sleep 0.05; done
sleep 1
kill -INT "$bench"
rc=0; wait "$bench" || rc=$?
cat "$WORK/int.stdout"
[ "$(json "$WORK/int.json" "j['verdict']")" = aborted ] || fail "SIGINT: verdict $(json "$WORK/int.json" "j['verdict']")"
[ "$rc" = 1 ] || fail "SIGINT: exit $rc"
[ "$(json "$WORK/int.json" "sorted(p['exit_code'] for p in j['processes'])")" = "[0, 0, 0, 0]" ] || \
  fail "SIGINT: services did not stop cleanly: $(json "$WORK/int.json" "j['processes']")"
assert_all_gone $(pids_of "$WORK/int.json")
left=$(orphan_shm "$shm_before" "$(pick_domain 5)")
[ -z "$left" ] || fail "SIGINT: shared-memory segments left behind: $left"
for f in "fastrtps_port$stale" "sem.fastrtps_port${stale}_mutex" "sem.fastrtps_port$((stale + 2))_mutex"; do
  grep -q "removed shared memory /dev/shm/$f of a dead port of domain $D5" "$WORK/int.stdout" ||
    fail "SIGINT run: the dead port file $f was not removed before the run"
done
grep -q "removed shared memory /dev/shm/$crashed made over a minute ago that no process uses" "$WORK/int.stdout" ||
  fail "SIGINT run: the crashed run's segment $crashed was not removed before the run"
[ ! -e "/dev/shm/$crashed" ] || fail "SIGINT run: $crashed is still there"
pass "SIGINT: run aborted, every service exited 0, no shared memory left, the dead ports of its domain and a crash's segment removed first"
