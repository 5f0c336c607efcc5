#!/usr/bin/env bash
# GIVEN a lockstep run of the nominal descent WHEN one service is stopped (SIGSTOP, by its pid) in
# flight THEN the bench names that service as stalled (its heartbeats stopped while the others'
# went on; not the plant blocked behind it), stops everything, exits 3 within a bound, nothing is
# left running, and the recording made so far is complete and readable. Each service in turn:
# the plant, the sensor emulator, the flight computer, the monitor.
#   tests/integration/stall_test.sh BIN_DIR WORK SOURCE_DIR
source "$(dirname "$0")/lib.sh"
BIN=$1
WORK=$2
SRC=$3
rm -rf "$WORK" && mkdir -p "$WORK"
SC=$SRC/deploy/scenarios/nominal.yaml
domain=$(pick_domain 13)

for svc in plant imu guidance monitor; do
  d=$WORK/$svc
  mkdir -p "$d"
  "$BIN/lunar-bench" run "$SC" --lockstep --quiet --no-live --domain "$domain" --out "$d/out" --json "$d/run.json" \
    > "$d/bench.log" 2>&1 &
  bench=$!
  pid=$(child_pid "$bench" "lunar-$svc") || { kill -INT $bench; wait $bench; fail "$svc: lunar-$svc never started"; }
  # in flight: the plant has stepped (its log says so once the run started)
  for i in $(seq 300); do
    grep -q "run started" "$d/out/logs/plant.log" 2> /dev/null && break
    sleep 0.1
  done
  sleep 1
  kill -STOP "$pid"
  t0=$(date +%s%N)
  rc=0
  for i in $(seq 900); do kill -0 $bench 2> /dev/null || break; sleep 0.1; done
  if kill -0 $bench 2> /dev/null; then
    kill -CONT "$pid"
    kill -INT $bench
    wait $bench
    fail "$svc: the bench did not end 90 s after lunar-$svc was stopped"
  fi
  wait $bench || rc=$?
  took=$(( ($(date +%s%N) - t0) / 1000000 ))
  [ "$rc" = 3 ] || { cat "$d/bench.log"; fail "$svc stopped: exit $rc (3 expected)"; }
  msg=$(json "$d/run.json" "j['message']")
  echo "$msg" | grep -q "^lunar-$svc (pid $pid) stalled: no heartbeat for" ||
    fail "$svc stopped: the message does not name it: $msg"
  assert_all_gone $(pids_of "$d/run.json")
  # the recording: finished (a summary section) and read whole by the project's reader
  "$BIN/lunar-monitor" info "$d/out/recording.mcap" > "$d/info.txt" 2>&1 ||
    fail "$svc stopped: the recording does not read: $(tail -3 "$d/info.txt")"
  grep -q "^state *complete" "$d/info.txt" || fail "$svc stopped: the recording is not complete: $(head -5 "$d/info.txt")"
  pass "lunar-$svc stopped in flight: named in $((took / 1000)).$((took % 1000 / 100)) s to the bench's exit: $msg"
done
