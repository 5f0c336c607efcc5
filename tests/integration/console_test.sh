#!/usr/bin/env bash
# The console in a real browser (Debian's chromium, driven by playwright-core from npm with its
# executablePath) during a real-time run of the short scenario: it connects, its plots update, the
# phase changes at ignition, abort asks for confirmation and is then accepted, guidance enters its
# abort phase, the run ends aborted; nothing but 127.0.0.1 is asked for. The screenshot is saved
# in the test's folder (docs/console.png is one of these).
source "$(dirname "$0")/lib.sh"
BIN=$1
WORK=$2
rm -rf "$WORK" && mkdir -p "$WORK/run"
JS=$HERE/../monitor/console
command -v chromium > /dev/null || fail "chromium not found (deploy/setup.sh installs it)"
[ -s "$BIN/../console/index.html" ] || fail "no console built in $BIN/../console (the lunar-console target)"
cp "$JS/package.json" "$JS/package-lock.json" "$WORK/"
(cd "$WORK" && npm ci --no-audit --no-fund --loglevel=error) || fail "npm ci of playwright-core failed (see above)"
cp "$JS/console_check.cjs" "$WORK/"
# The short scenario for 45 s in real time, its flight computer igniting (BRAKING) at 20 s: the
# page has 20 s to open while the bench starts, on a loaded machine too.
sed -e 's/^  ignition_time_s: 10$/  ignition_time_s: 20/' -e "s|^base: ../../../deploy/|base: $HERE/../../deploy/|" \
  "$HERE/flight/short.yaml" > "$WORK/flight.yaml"
grep -q "^  ignition_time_s: 20$" "$WORK/flight.yaml" || fail "no ignition_time_s in $HERE/flight/short.yaml"
sed -e 's/^duration_s: 20/duration_s: 45/' -e "s|^flight: ../flight/short.yaml|flight: $WORK/flight.yaml|" \
  "$HERE/scenarios/short.yaml" > "$WORK/console.yaml"
grep -q "^flight: $WORK/flight.yaml" "$WORK/console.yaml" || fail "the console scenario's flight file"
# The browser starts first, beside the bench (a slow start under load must not miss the ignition);
# it opens the console once the URL is in $WORK/url.
rc=0
timeout 240 node "$WORK/console_check.cjs" "$WORK/url" "$WORK/console.png" "$WORK/console.json" > "$WORK/check.json" &
check=$!
timeout 300 "$BIN/lunar-bench" run "$WORK/console.yaml" --realtime --quiet --domain "$(pick_domain 5)" --live-port 0 \
  --out "$WORK/run/out" --json "$WORK/run/run.json" > "$WORK/run/bench.log" 2>&1 &
bench=$!
trap 'kill "$bench" "$check" 2>/dev/null || true' EXIT
for _ in $(seq 600); do
  grep -q "^live: " "$WORK/run/bench.log" && break
  kill -0 "$bench" 2>/dev/null || { cat "$WORK/run/bench.log"; fail "the bench ended before it printed the console"; }
  sleep 0.1
done
url=$(sed -n 's/^live: .*  console \(http:[^ ]*\)  operator token .*/\1/p' "$WORK/run/bench.log")
[ -n "$url" ] || { cat "$WORK/run/bench.log"; fail "the bench did not print the console's address"; }
echo "$url" | grep -qE '^http://127\.0\.0\.1:[0-9]+/#token=[0-9a-f]{32}$' || fail "console address: $url"
echo "$url" > "$WORK/url.part" && mv "$WORK/url.part" "$WORK/url"
wait "$check" || rc=$?
[ "$rc" = 0 ] || { cat "$WORK/run/bench.log"; cat "$WORK/console.json" 2>/dev/null | head -c 3000; fail "the browser check failed"; }
rc=0
wait "$bench" || rc=$?
trap - EXIT
[ "$(json "$WORK/run/run.json" "j['verdict']")" = aborted ] || { cat "$WORK/run/bench.log"; fail "the run did not end aborted"; }
grep -q "operator command abort from the live stream sent" "$WORK/run/out/logs/monitor.log" ||
  fail "the monitor did not send the console's abort"
[ "$(grep -c "operator command " "$WORK/run/out/logs/monitor.log")" = 1 ] || fail "more than one command went out"
[ -s "$WORK/console.png" ] || fail "no screenshot"
pass "console in chromium: $(cat "$WORK/check.json" | head -c 400); screenshot $WORK/console.png"
