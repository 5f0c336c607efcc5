#!/usr/bin/env bash
# The monitor's live stream, read by Foxglove's own client (@foxglove/ws-protocol over ws, the CDR
# decoded against the advertised IDL with @foxglove/omgidl-serialization; npm ci from
# tests/monitor/live's lock file) during a lockstep run:
#   1. the bench prints where the stream is; serverInfo has the time and clientPublish
#      capabilities; the bench's topics are cdr with their omgidl schema, the monitor's own
#      (reference trajectory, latency probe) json with a JSON Schema; time frames carry sim time;
#      the latency probes carry the plant's, the monitor's receipt and sending wall times in order;
#   2. every message the client decoded is in the same run's recording (read with @mcap/core)
#      with the same values, and on every data topic it got all of them from its first one on
#      (lockstep: nothing dropped);
#   3. operator commands: a wrong token, a missing one (a second client) and a site off the
#      sphere are refused with the reason; abort with the token is accepted, goes out on
#      BenchControl, and guidance enters its abort phase; the run ends aborted.
source "$(dirname "$0")/lib.sh"
BIN=$1
WORK=$2
rm -rf "$WORK" && mkdir -p "$WORK/run"
LIVE_JS=$HERE/../monitor/live
for cmd in node npm; do
  command -v "$cmd" > /dev/null || fail "$cmd not found (deploy/setup.sh installs nodejs and npm)"
done
cp "$LIVE_JS/package.json" "$LIVE_JS/package-lock.json" "$WORK/"
(cd "$WORK" && npm ci --no-audit --no-fund --loglevel=error) || fail "npm ci of the live clients failed (see above)"
cp "$LIVE_JS/live_check.cjs" "$WORK/"
# The short scenario flown for 30 s: the abort goes out at 5 s of sim time, in the coast.
sed -e 's/^duration_s: 20/duration_s: 30/' -e "s|^flight: ../flight/|flight: $HERE/flight/|" \
  "$HERE/scenarios/short.yaml" > "$WORK/live.yaml"

timeout 300 "$BIN/lunar-bench" run "$WORK/live.yaml" --lockstep --quiet --domain "$(pick_domain 4)" --live-port 0 \
  --out "$WORK/run/out" --json "$WORK/run/run.json" > "$WORK/run/bench.log" 2>&1 &
bench=$!
trap 'kill "$bench" 2>/dev/null || true' EXIT
for _ in $(seq 600); do
  [ -s "$WORK/run/out/live.json" ] && break
  kill -0 "$bench" 2>/dev/null || { cat "$WORK/run/bench.log"; fail "the bench ended before the live stream started"; }
  sleep 0.1
done
[ -s "$WORK/run/out/live.json" ] || fail "no OUT/live.json after 60 s"
url=$(json "$WORK/run/out/live.json" "j['url']")
token=$(json "$WORK/run/out/live.json" "j['token']")
[ "$(stat -c %a "$WORK/run/out/live.json")" = 600 ] || fail "live.json (it holds the token) is readable by others"
echo "$url" | grep -qE '^ws://127\.0\.0\.1:[0-9]+/$' || fail "live stream not on 127.0.0.1: $url"
rc=0
timeout 300 node "$WORK/live_check.cjs" watch "$url" "$token" "$WORK/live.json" 5 > "$WORK/watch.json" || rc=$?
[ "$rc" = 0 ] || { cat "$WORK/run/bench.log"; fail "the live client failed (exit $rc)"; }
rc=0
wait "$bench" || rc=$?
trap - EXIT
cat "$WORK/run/bench.log"
grep -q "^live: $url  console http://127.0.0.1:[0-9]*/#token=$token  operator token $token" "$WORK/run/bench.log" ||
  fail "the bench did not print where the live stream is"
! grep -q "$token" "$WORK/run/out/logs/monitor.log" || fail "the operator token is in the monitor's log"

python3 - "$WORK/live.json" "$WORK/run/run.json" "$WORK/run/out/digest.json" "$WORK/run/out/logs/monitor.log" <<'PY' ||
import json, sys
live = json.load(open(sys.argv[1]))
run = json.load(open(sys.argv[2]))
digest = json.load(open(sys.argv[3]))
log = open(sys.argv[4]).read()
info = live["serverInfo"]
assert info["name"] == "lunar-monitor" and set(info["capabilities"]) == {"time", "clientPublish"}, info
assert info["supportedEncodings"] == ["json"] and info["metadata"]["scenario"] == "short", info
topics = {c["topic"] for c in live["channels"]}
assert {"lunar/TruthState", "lunar/GuidanceStatus", "lunar/Heartbeat", "lunar/BenchControl",
        "lunar/monitor/ReferenceTrajectory", "lunar/monitor/StreamProbe"} <= topics, topics
probes = live["probes"]
assert len(probes) >= 5, f"{len(probes)} latency probes"
for t, p in probes:
    assert p["topic"] == "lunar/TruthState" and p["seq"] % 64 == 0 and int(t) == p["sim_time_ns"], p
    assert 0 < p["source_wall_ns"] <= p["receipt_wall_ns"] <= p["sent_wall_ns"], p
# time frames: sim time, never backwards, up to the end of the 30 s run (the monitor sends one per
# 50 ms of wall time when sim time moved, so how many depends on the run's pace: at least the few
# the abort at 5 s and the end need)
assert live["timeFrames"] >= 5 and live["timeBackwards"] == 0, (live["timeFrames"], live["timeBackwards"])
assert 25e9 <= int(live["lastTimeNs"]) <= 30.1e9, live["lastTimeNs"]
ref = live["refusals"]
assert ref["wrongToken"]["level"] == 2 and ref["wrongToken"]["message"] == "refused: token: wrong", ref
assert ref["noToken"]["level"] == 2 and ref["noToken"]["message"].startswith("refused: token: missing"), ref
assert ref["offSphere"]["message"] == "refused: lat_deg: 95 outside [-90.0, 90.0]", ref
acc = live["abortAccepted"]
assert acc and acc["level"] == 0 and acc["message"] == "accepted: abort queued for the flight computer", acc
sent, seen = int(live["abortSentAtNs"]), live["abortPhaseAtNs"]
assert seen is not None, f"guidance never reported its abort phase; phases {live['phases']}"
assert 5e9 <= sent <= int(seen) <= sent + 5e9, (sent, seen)  # the next guidance cycles, via the 20 Hz drains
# nothing before the abort was an abort (the refused commands did nothing)
assert all(p != 5 for t, p in live["phases"] if int(t) < sent), live["phases"]
assert run["verdict"] == "aborted", run["verdict"]
assert "operator command abort from the live stream sent at t = " in log, "monitor log"
assert log.count("operator command ") == 1, "a refused command went out"
l = digest["live"]
assert l["messages_dropped"] == 0 and l["clients_connected"] >= 2 and l["client_errors"] == 3, l
print(f"abort sent at {sent / 1e9:.3f} s, abort phase at {int(seen) / 1e9:.3f} s; {l['messages_sent']} messages sent live")
PY
  fail "live stream"
node "$WORK/live_check.cjs" compare "$WORK/live.json" "$WORK/run/out/recording.mcap" > "$WORK/compare.json" ||
  fail "the live messages and the recording disagree"
pass "live stream: $(cat "$WORK/watch.json" | head -c 300)"
pass "live messages against the recording: $(cat "$WORK/compare.json")"
