#!/usr/bin/env bash
# GIVEN a passive probe participant (lunar-dds-probe, loopback-only profile, no endpoints) on the
# domain of a bench run WHEN the short scenario runs on the real multi-process bench THEN DDS
# discovery shows that the guidance process announces no reader of TruthState (by topic or type),
# while
# - the same discovery data shows guidance's readers of ImuSample, AltimeterSample and
#   VelocimeterSample (the probe sees guidance's endpoints completely), and
# - it shows a TruthState reader of imu or monitor (the probe would see one of guidance).
# Participants are tied to processes by PID: Fast DDS puts the low 16 bits of the process id in
# bytes 4-5 of a participant's GUID prefix, and the bench summary lists every service's PID. A
# participant name, when one is announced, must agree.
source "$(dirname "$0")/lib.sh"
BIN=$1
PROBE_BIN=$2
WORK=$3
rm -rf "$WORK" && mkdir -p "$WORK"
SC=$HERE/scenarios/short.yaml
DOMAIN=$(pick_domain 11)
PROBE=
cleanup() { if [ -n "$PROBE" ]; then kill "$PROBE" 2>/dev/null || true; fi; }
trap cleanup EXIT

# 1. The probe listens first, so it sees every participant of the run from its start.
"$PROBE_BIN/lunar-dds-probe" --domain "$DOMAIN" --duration-s 280 --out "$WORK/discovery.jsonl" \
  2> "$WORK/probe.err" &
PROBE=$!
for _ in $(seq 100); do grep -q "listening on domain" "$WORK/probe.err" 2>/dev/null && break; sleep 0.05; done
grep -q "listening on domain" "$WORK/probe.err" || fail "the probe did not start: $(cat "$WORK/probe.err")"

# 2. The bench on the same domain.
rc=0
timeout 240 "$BIN/lunar-bench" run "$SC" --lockstep --quiet --domain "$DOMAIN" \
  --out "$WORK/run" --json "$WORK/run.json" > "$WORK/run.stdout" 2>&1 || rc=$?
cat "$WORK/run.stdout"
case $rc in 0 | 1) ;; *) fail "bench run: exit code $rc, expected 0 or 1 (the run completed)" ;; esac
assert_all_gone $(pids_of "$WORK/run.json")
[ "$(json "$WORK/run.json" "sorted(p['name'] for p in j['processes'] if p['exit_code']==0)")" = \
  "['guidance', 'imu', 'monitor', 'plant']" ] || fail "a service did not exit 0"

# 3. Stop the probe by its PID; it writes what it saw on the way out.
kill -TERM "$PROBE"
prc=0
wait "$PROBE" || prc=$?
cat "$WORK/probe.err"
[ "$prc" = 0 ] || fail "probe: exit code $prc"
assert_all_gone "$PROBE"
PROBE=
[ -s "$WORK/discovery.jsonl" ] || fail "the probe recorded no endpoint"
pass "probe ran through the bench run: $(wc -l < "$WORK/discovery.jsonl") endpoints announced on domain $DOMAIN"

# 4. The guidance process's readers, tied to it by PID (tests/integration/reader_set.py): one
# participant named guidance; (a) its sensor readers (positive control); (b) no TruthState reader;
# (b') exactly a flight computer's readers; (c) the probe sees imu's or monitor's TruthState reader.
python3 "$HERE/reader_set.py" "$WORK/discovery.jsonl" "$WORK/run.json" guidance || fail "guidance's reader set (above)"
pass "guidance is truth-isolated by its DDS reader set"
