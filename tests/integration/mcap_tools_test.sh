#!/usr/bin/env bash
# lunar-monitor's commands on a recording, checked against independent readers (@mcap/core and
# Foxglove's omgidl decoder, npm ci from tests/monitor/live's lock file):
#   1. info --json: every channel's count is what @mcap/core counts; complete; no gaps in a
#      lockstep run; the text form says the same;
#   2. export --topic lunar/TruthState --csv: a row per message, a column per field, every value
#      the one the independent decoder reads;
#   3. replay --speed 20: Foxglove's client gets, decoded, exactly the recording's messages (from
#      its first on), serverInfo says replay, an operator command is refused with the reason;
#   4. bad input: a file cut anywhere, a flipped byte, junk, an unknown topic, a speed out of
#      bounds: one line naming the byte offset (or the option and its bound), exit 2, no crash.
source "$(dirname "$0")/lib.sh"
BIN=$1
WORK=$2
rm -rf "$WORK" && mkdir -p "$WORK/run"
LIVE_JS=$HERE/../monitor/live
cp "$LIVE_JS/package.json" "$LIVE_JS/package-lock.json" "$WORK/"
(cd "$WORK" && npm ci --no-audit --no-fund --loglevel=error) || fail "npm ci of the live clients failed (see above)"
cp "$LIVE_JS/live_check.cjs" "$WORK/"
sed -e "s|^flight: ../flight/|flight: $HERE/flight/|" "$HERE/scenarios/short.yaml" > "$WORK/short.yaml"
# 20 s of the short scenario: no touchdown, so its limits fail (exit 1); the recording is complete.
rc=0
timeout 300 "$BIN/lunar-bench" run "$WORK/short.yaml" --lockstep --quiet --no-live --domain "$(pick_domain 6)" \
  --out "$WORK/run/out" --json "$WORK/run/run.json" > "$WORK/run/bench.log" 2>&1 || rc=$?
[ "$rc" = 1 ] && [ "$(json "$WORK/run/run.json" "j['verdict']")" = no_touchdown ] ||
  { cat "$WORK/run/bench.log"; fail "the bench run failed (exit $rc)"; }
REC=$WORK/run/out/recording.mcap
MON=$BIN/lunar-monitor

# 1. info
"$MON" info "$REC" > "$WORK/info.txt" || { cat "$WORK/info.txt"; fail "info exited $?"; }
"$MON" info "$REC" --json > "$WORK/info.json" || fail "info --json failed"
node "$WORK/live_check.cjs" counts "$REC" > "$WORK/counts.json" || fail "@mcap/core could not read the recording"
python3 - "$WORK/info.json" "$WORK/counts.json" "$WORK/info.txt" <<'PY' || fail "info"
import json, sys
info = json.load(open(sys.argv[1])); ref = json.load(open(sys.argv[2])); text = open(sys.argv[3]).read()
assert info["state"] == "complete" and info["error"] is None, info["state"]
got = {c["topic"]: c["messages"] for c in info["channels"]}
assert got == ref["perTopic"], (got, ref["perTopic"])
assert info["messages"] == sum(ref["perTopic"].values())
assert info["chunks"]["count"] == ref["chunks"] and info["chunks"]["compression"] == ["zstd"], info["chunks"]
assert 19.9 <= info["end_s"] <= 20.1 and info["start_s"] <= 0.1, (info["start_s"], info["end_s"])
for c in info["channels"]:
    if c["topic"] in ("lunar/TruthState", "lunar/ImuSample", "lunar/NavState", "lunar/GuidanceStatus",
                      "lunar/Heartbeat", "lunar/SimClock"):
        assert c["gaps_checked"] and c["gaps"] == 0 and c["backwards"] == 0 and c["undecoded"] == 0, c
hb = next(c for c in info["channels"] if c["topic"] == "lunar/Heartbeat")
assert hb["writers"] >= 4, hb  # plant, imu, guidance, monitor, bench: one sequence each
assert info["metadata"]["lunar_run"]["scenario"] == "short", info["metadata"]
assert info["metadata"]["lunar_streams"]["gaps_total"] == "0", info["metadata"]["lunar_streams"]
assert any(a["name"] == "short.yaml" for a in info["attachments"]), info["attachments"]
assert "state        complete: summary, indexes and CRCs checked" in text, text
assert "lunar/TruthState" in text and "0 (0) over 1 writer" in text, text
print(f"info: {info['messages']} messages, {len(got)} channels, {info['chunks']['count']} chunks")
PY

# 2. export
"$MON" export "$REC" --topic lunar/TruthState --csv "$WORK/truth.csv" 2> "$WORK/export.err" ||
  { cat "$WORK/export.err"; fail "export failed"; }
node "$WORK/live_check.cjs" exportcheck "$REC" lunar/TruthState "$WORK/truth.csv" > "$WORK/exportcheck.json" ||
  fail "the exported CSV is not what the independent decoder reads"
grep -q "rows of lunar/TruthState" "$WORK/export.err" || fail "export did not say what it wrote: $(cat "$WORK/export.err")"

# 3. replay, watched by Foxglove's client
"$MON" replay "$REC" --speed 20 --live-port 0 --exit-at-end > "$WORK/replay.log" 2>&1 &
replay=$!
trap 'kill "$replay" 2>/dev/null || true' EXIT
for _ in $(seq 100); do
  grep -q "^replay: ws://" "$WORK/replay.log" && break
  kill -0 "$replay" 2>/dev/null || { cat "$WORK/replay.log"; fail "replay ended before it served"; }
  sleep 0.1
done
url=$(sed -n 's|^replay: \(ws://127\.0\.0\.1:[0-9]*/\) .*|\1|p' "$WORK/replay.log")
[ -n "$url" ] || { cat "$WORK/replay.log"; fail "replay did not print its address"; }
timeout 120 node "$WORK/live_check.cjs" watch "$url" none "$WORK/replay.json" > "$WORK/replay-watch.json" ||
  { cat "$WORK/replay.log"; fail "the client of the replay failed"; }
rc=0
wait "$replay" || rc=$?
trap - EXIT
[ "$rc" = 0 ] || { cat "$WORK/replay.log"; fail "replay exited $rc"; }
node "$WORK/live_check.cjs" compare "$WORK/replay.json" "$REC" > "$WORK/replay-compare.json" ||
  fail "the replayed messages and the recording disagree"
python3 - "$WORK/replay.json" "$WORK/replay-compare.json" "$WORK/info.json" <<'PY' || { cat "$WORK/replay.log"; fail "replay"; }
import json, sys
live = json.load(open(sys.argv[1])); cmp = json.load(open(sys.argv[2])); info = json.load(open(sys.argv[3]))
md = live["serverInfo"]["metadata"]
assert md["mode"] == "replay" and md["scenario"] == "short" and md["replay_speed"] == "20", md
assert "scenario_file" not in md and float(md["moon_radius_m"]) > 1.7e6 and "site_lat_deg" in md, md
ref = live["refusals"]["wrongToken"]
assert ref["level"] == 2 and "replay of a recorded run" in ref["message"], ref
# from the first message on, everything: at 20x nothing was thinned, and it started at the start
truth = cmp["lunar/TruthState"]
assert truth["live"] == truth["recorded"], truth
assert int(live["lastTimeNs"]) >= 19.9e9, live["lastTimeNs"]
print(f"replay: {sum(v['live'] for v in cmp.values())} data messages decoded, all of the recording")
PY

# Ctrl-C while it waits for its first client: a clean end (exit 0), nothing served.
"$MON" replay "$REC" --live-port 0 > "$WORK/replay-int.log" 2>&1 &
replay=$!
trap 'kill "$replay" 2>/dev/null || true' EXIT
for _ in $(seq 300); do
  grep -q "^replay: waiting for a client" "$WORK/replay-int.log" && break
  sleep 0.1
done
grep -q "^replay: waiting for a client" "$WORK/replay-int.log" ||
  { cat "$WORK/replay-int.log"; fail "replay did not wait for a client within 30 s"; }
kill -INT "$replay"
rc=0
wait "$replay" || rc=$?
trap - EXIT
[ "$rc" = 0 ] || { cat "$WORK/replay-int.log"; fail "replay interrupted while waiting: exit $rc"; }
grep -q "^replay: 0 of [0-9]* messages" "$WORK/replay-int.log" || { cat "$WORK/replay-int.log"; fail "replay interrupted"; }

# 4. bad input: one line with the byte offset, exit 2
bad() {  # bad NAME EXPECTED_PATTERN COMMAND...
  local name=$1 pattern=$2 rc=0
  shift 2
  "$@" > "$WORK/$name.out" 2> "$WORK/$name.err" || rc=$?
  [ "$rc" = 2 ] || fail "$name: exit $rc, not 2: $(cat "$WORK/$name.err")"
  grep -qE -- "$pattern" "$WORK/$name.err" || fail "$name: no line matching '$pattern': $(cat "$WORK/$name.err")"
}
size=$(stat -c %s "$REC")
for cut in 0 5 100 $((size / 3)) $((size / 2)) $((size - 30)) $((size - 1)); do
  head -c "$cut" "$REC" > "$WORK/cut.mcap"
  bad "cut-$cut" "cut.mcap: byte [0-9]+: " "$MON" info "$WORK/cut.mcap"
  [ "$(wc -l < "$WORK/cut-$cut.err")" = 1 ] || fail "cut at $cut: more than one line: $(cat "$WORK/cut-$cut.err")"
done
# a cut recording still exports what it holds, and says where it was cut
head -c $((size / 2)) "$REC" > "$WORK/half.mcap"
bad export-half "half.mcap: byte [0-9]+: .*cut recording" "$MON" export "$WORK/half.mcap" --topic lunar/TruthState \
  --csv "$WORK/half.csv"
rows=$(($(wc -l < "$WORK/half.csv") - 1))
[ "$rows" -gt 100 ] || fail "the first half of the recording exported $rows rows"
python3 - "$REC" "$WORK/flip.mcap" "$size" <<'PY'
import sys
b = bytearray(open(sys.argv[1], "rb").read()); b[int(sys.argv[3]) // 2] ^= 0x10; open(sys.argv[2], "wb").write(b)
PY
bad flip "flip.mcap: byte [0-9]+: .*(CRC|zstd)" "$MON" info "$WORK/flip.mcap"
bad flip-replay "flip.mcap: byte [0-9]+: " "$MON" replay "$WORK/flip.mcap" --no-wait --exit-at-end --live-port 0
echo "not a recording at all" > "$WORK/junk.mcap"
bad junk "junk.mcap: byte 0: not an MCAP file" "$MON" info "$WORK/junk.mcap"
bad missing "nope.mcap: byte 0: cannot open" "$MON" info "$WORK/nope.mcap"
bad topic "--topic lunar/Nope: not in .* \(its topics: .*lunar/TruthState" "$MON" export "$REC" --topic lunar/Nope \
  --csv "$WORK/nope.csv"
bad speed "--speed 500: outside \[0.1, 100\]" "$MON" replay "$REC" --speed 500
pass "info, export and replay of a recording: $(cat "$WORK/exportcheck.json")"
