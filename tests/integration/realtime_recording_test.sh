#!/usr/bin/env bash
# GIVEN a real-time run WHEN the monitor stalls (SIGSTOP for 1.5 s, then SIGCONT) THEN the
# recording still holds every sample of every data writer (not the heartbeats: see below): the
# writers are reliable (KEEP_LAST 1000) for the recorder's reliable readers while the control loop
# reads best effort. Checked:
# digest.json and the recording's own lunar_streams record say 0 gaps, every TruthState from
# sequence 1 to the last one (20 s at 200 Hz) is in the file, and the receipt times show the
# stall (the samples of those 1.5 s arrived after it, late but all there); the flight itself
# kept the wall clock.
source "$(dirname "$0")/lib.sh"
BIN=$1
WORK=$2
rm -rf "$WORK" && mkdir -p "$WORK"
sed -e "s|^flight: ../flight/|flight: $HERE/flight/|" "$HERE/scenarios/short.yaml" > "$WORK/rt.yaml"
# The monitor through a wrapper that stalls it (its own child, signalled by PID) 6 s into the run.
mkdir -p "$WORK/bin"
for s in plant imu guidance bench; do ln -sf "$BIN/lunar-$s" "$WORK/bin/lunar-$s"; done
cat > "$WORK/bin/lunar-monitor" <<SH
#!/usr/bin/env bash
"$BIN/lunar-monitor" "\$@" &
child=\$!
trap 'kill -CONT \$child 2>/dev/null; kill \$child 2>/dev/null' TERM INT
sleep 6
kill -STOP \$child
date +%s%N > "$WORK/stopped_at"
sleep 1.5
kill -CONT \$child
wait \$child
SH
chmod +x "$WORK/bin/lunar-monitor"
rc=0
timeout 120 "$BIN/lunar-bench" run "$WORK/rt.yaml" --realtime --quiet --no-live --domain "$(pick_domain 7)" \
  --bin-dir "$WORK/bin" --out "$WORK/out" --json "$WORK/rt.json" > "$WORK/bench.log" 2>&1 || rc=$?
[ -s "$WORK/stopped_at" ] || { cat "$WORK/bench.log"; fail "the monitor was never stalled"; }
cat "$WORK/bench.log"
[ "$rc" = 1 ] || fail "exit $rc (expected 1: completed without touchdown)"
"$BIN/lunar-monitor" info "$WORK/out/recording.mcap" --json > "$WORK/info.json" || fail "info: the recording"
"$BIN/lunar-monitor" export "$WORK/out/recording.mcap" --topic lunar/TruthState --csv "$WORK/truth.csv" 2> /dev/null ||
  fail "export of TruthState"
python3 - "$WORK/rt.json" "$WORK/out/digest.json" "$WORK/info.json" "$WORK/truth.csv" <<'PY' || fail "the recording lost samples"
import csv, json, sys
run = json.load(open(sys.argv[1])); digest = json.load(open(sys.argv[2])); info = json.load(open(sys.argv[3]))
assert run["mode"] == "realtime" and 0.9 <= run["real_time_factor"] <= 1.1, (run["mode"], run["real_time_factor"])
assert digest["gaps"] == 0, {k: v for k, v in digest["streams"].items() if v["gaps"]}
streams = info["metadata"]["lunar_streams"]
assert streams["gaps_total"] == "0", streams
assert all("gaps=0 " in v for k, v in streams.items() if "=" in v), streams
rows = list(csv.DictReader(open(sys.argv[4])))
seqs = [int(r["header.seq"]) for r in rows]
assert seqs == list(range(1, len(seqs) + 1)), "TruthState sequence numbers are not 1..N"
assert len(seqs) == 4001, f"{len(seqs)} TruthState samples, 20 s at 200 Hz is 4001"
# the stall: the biggest pause between two receipts (publish time = wall time of receipt)
rx = [int(r["publish_time_ns"]) for r in rows]
pause = max(b - a for a, b in zip(rx, rx[1:])) / 1e9
assert pause >= 1.3, f"no stall seen in the receipt times (longest pause {pause:.3f} s)"
# every data topic (those of the run digest; heartbeats are liveness, the latest per process by
# design: KEEP_LAST 1 at the writer, so a stalled monitor may miss some, and they are not checked)
data = {k.rsplit("/", 1)[0] for k in digest["streams"]}
assert {"lunar/TruthState", "lunar/ImuSample", "lunar/NavState", "lunar/GuidanceStatus"} <= data, data
for c in info["channels"]:
    if c["topic"] in data:
        assert c["gaps_checked"] and c["gaps"] == 0 and c["backwards"] == 0, c
print(f"monitor stalled {pause:.2f} s; {len(seqs)} TruthState samples 1..{seqs[-1]}, 0 gaps in "
      f"{digest['samples']} samples; real-time factor {run['real_time_factor']:.3f}")
PY
pass "real-time recording through a 1.5 s stall of the monitor: nothing lost"
