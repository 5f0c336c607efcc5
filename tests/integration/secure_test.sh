#!/usr/bin/env bash
# DDS Security (issue 15, item 6), on the terminal-gate descent in lockstep:
# GIVEN deploy/security/make-security.sh's CAs, certificates and signed permissions
# 1. WHEN an intruder (lunar-dds-probe, no certificate) joins a plain run's domain and writes a
#    BenchControl CMD_ABORT with the run's id THEN it sees the bench's topics and guidance aborts:
#    the attack works without security (the control of this test);
# 2. WHEN the same run flies with --secure THEN it lands as the plain one does (the same digest),
#    and neither an intruder without a certificate nor one with a certificate of another CA
#    discovers any bench topic or gets its CMD_ABORT to a reader;
# 3. WHEN the sensor emulator's permissions leave out publishing ImuSample THEN it cannot create
#    that writer, and the run fails naming it;
# and reports what --secure costs in real-time factor.
#   tests/integration/secure_test.sh BIN_DIR PROBE_BIN_DIR WORK SOURCE_DIR
source "$(dirname "$0")/lib.sh"
BIN=$1
PROBE_BIN=$2
WORK=$3
SRC=$4
rm -rf "$WORK" && mkdir -p "$WORK"
SC=$SRC/deploy/scenarios/terminal-gate.yaml
domain=$(pick_domain 19)
PROBES=()
bench=
# On any exit: the probes and a bench still running stopped by pid (SIGINT, then SIGKILL after 30 s).
cleanup() {
  for p in "${PROBES[@]+"${PROBES[@]}"}"; do kill -KILL "$p" 2> /dev/null || true; done
  if [ -n "$bench" ] && kill -0 "$bench" 2> /dev/null; then
    kill -INT "$bench"
    timeout 30 tail --pid="$bench" -f /dev/null || kill -KILL "$bench" 2> /dev/null || true
  fi
}
trap cleanup EXIT

"$SRC/deploy/security/make-security.sh" "$WORK/rogue" --org "Another bench" > /dev/null || fail "make-security.sh (rogue)"
"$SRC/deploy/security/make-security.sh" "$WORK/deny" --deny imu:lunar/ImuSample > /dev/null ||
  fail "make-security.sh --deny"
grep -q "lunar/ImuSample" "$WORK/deny/permissions-imu.xml" && fail "--deny left ImuSample in the imu's permissions"

# The run id the bench gave its services (the plant's --run-id), polled for at most 30 s.
run_id_of() {
  local pid
  pid=$(child_pid "$1" lunar-plant) || return 1
  tr '\0' '\n' < "/proc/$pid/cmdline" | grep -A1 -x -- --run-id | tail -1
}

# fly NAME [BENCH ARGS...]: the bench in the background; $bench its pid
fly() {
  local name=$1
  shift
  "$BIN/lunar-bench" run "$SC" --lockstep --quiet --no-live --domain "$domain" --out "$WORK/$name" \
    --json "$WORK/$name.json" "$@" > "$WORK/$name.log" 2>&1 &
  bench=$!
}
# intrude NAME RUN_ID [PROBE ARGS...]: a probe that listens and writes CMD_ABORT for RUN_ID
intrude() {
  local name=$1 id=$2
  shift 2
  "$PROBE_BIN/lunar-dds-probe" --domain "$domain" --duration-s 60 --out "$WORK/$name.jsonl" \
    --inject-abort "$id" --inject-report "$WORK/$name-inject.json" "$@" 2> "$WORK/$name.err" &
  PROBES+=($!)
}
# finish NAME: waits for the bench ($bench; its exit code in $rc), then stops the probes and waits for them
finish() {
  rc=0
  timeout 120 tail --pid="$bench" -f /dev/null || fail "$1: the bench did not end in 120 s"
  wait "$bench" || rc=$?
  bench=
  for p in "${PROBES[@]+"${PROBES[@]}"}"; do
    kill -TERM "$p" 2> /dev/null || true
    timeout 30 tail --pid="$p" -f /dev/null || fail "$1: a probe did not end 30 s after SIGTERM"
    wait "$p" || fail "$1: a probe failed: $(cat "$WORK"/*.err)"
  done
  PROBES=()
}
# the bench's endpoints a probe saw (not the probes' own)
lunar_endpoints() { grep '"topic":"lunar/' "$1" | grep -vc '"participant":"lunar-dds-probe' || true; }

# 1. Plain: the intruder gets in.
fly plain-attacked
id=$(run_id_of "$bench") || fail "plain: no plant"
intrude plain-intruder "$id"
finish plain-attacked
[ "$(json "$WORK/plain-attacked.json" "j['guidance_aborted']")" = True ] ||
  fail "plain: the intruder's CMD_ABORT did not reach guidance (rc $rc): the test cannot see an attack"
n=$(lunar_endpoints "$WORK/plain-intruder.jsonl")
[ "$n" -gt 5 ] || fail "plain: the intruder discovered only $n bench endpoints"
m=$(json "$WORK/plain-intruder-inject.json" "j['max_matched_readers']")
[ "$m" -ge 1 ] || fail "plain: the intruder's writer matched no reader"
pass "plain run: an intruder without a certificate discovered $n bench endpoints, its CMD_ABORT matched $m readers and guidance aborted"

# 2. Plain and secure, unattacked and attacked.
fly plain
finish plain
[ "$rc" = 0 ] || { cat "$WORK/plain.log"; fail "plain: exit $rc"; }
fly secure --secure  # the certificates made by the bench, in OUT/security
id=$(run_id_of "$bench") || fail "secure: no plant"
intrude nocert "$id"
intrude rogue "$id" --secure "$WORK/rogue" --identity monitor
finish secure
[ "$rc" = 0 ] || { cat "$WORK/secure.log"; fail "secure: exit $rc"; }
[ "$(json "$WORK/secure.json" "j['guidance_aborted']")" = False ] || fail "secure: guidance aborted"
[ -s "$WORK/secure/security/governance.p7s" ] && [ -s "$WORK/secure/security/permissions-plant.p7s" ] ||
  fail "secure: the bench made no certificates in OUT/security"
assert_all_gone $(pids_of "$WORK/secure.json")
d_plain=$(json "$WORK/plain/digest.json" "j['digest']")
d_secure=$(json "$WORK/secure/digest.json" "j['digest']")
[ "$d_plain" = "$d_secure" ] || fail "secure: digest $d_secure, plain $d_plain"
for who in nocert rogue; do
  n=$(lunar_endpoints "$WORK/$who.jsonl")
  [ "$n" = 0 ] || fail "secure: the $who intruder discovered $n bench endpoints: $(head -3 "$WORK/$who.jsonl")"
  m=$(json "$WORK/$who-inject.json" "j['max_matched_readers']")
  [ "$m" = 0 ] || fail "secure: the $who intruder's writer matched $m readers"
done
rtf_plain=$(json "$WORK/plain.json" "round(j['real_time_factor'], 1)")
rtf_secure=$(json "$WORK/secure.json" "round(j['real_time_factor'], 1)")
pass "secure run: landed, digest $d_secure as the plain run's; intruders without a certificate and with another CA's: 0 bench endpoints, 0 readers matched; ${rtf_secure}x real time against ${rtf_plain}x plain"

# 3. A service whose permissions leave a topic out.
fly deny --secure --security-dir "$WORK/deny"
finish deny
[ "$rc" = 3 ] || { cat "$WORK/deny.log"; fail "deny: exit $rc (3 expected)"; }
msg=$(json "$WORK/deny.json" "j['message']")
echo "$msg" | grep -q "^lunar-imu " || fail "deny: the message does not name the sensor emulator: $msg"
grep -q "cannot create writer on lunar/ImuSample" "$WORK/deny/logs/imu.log" ||
  fail "deny: the imu's log does not say its ImuSample writer was refused: $(tail -3 "$WORK/deny/logs/imu.log")"
assert_all_gone $(pids_of "$WORK/deny.json")
pass "permissions without ImuSample: the sensor emulator could not publish it, the run failed naming it: $msg"
