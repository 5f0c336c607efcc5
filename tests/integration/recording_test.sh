#!/usr/bin/env bash
# The monitor's recording, read by an independent MCAP implementation (@mcap/core with fzstd,
# npm ci from tests/monitor/mcap's lock file):
#   1. a lockstep run's recording is indexed and chunked (zstd), every message of the run is in
#      it (the monitor's own count), every chunk and attachment CRC checks, the metadata names
#      the run, the scenario file is attached byte for byte, log time is sim time and publish
#      time the wall time of receipt;
#   2. cut at every chunk boundary and inside every chunk, the file gives a stream reader exactly
#      the messages of the chunks complete before the cut;
#   3. a monitor killed by SIGKILL mid-run leaves a file a stream reader reads to its last chunk;
#   4. a disk that fills up mid-run fails the run (exit 3), the monitor naming the file and the
#      reason.
source "$(dirname "$0")/lib.sh"
BIN=$1
WORK=$2
rm -rf "$WORK" && mkdir -p "$WORK"
SC=$HERE/scenarios/short.yaml
MCAP_JS=$HERE/../monitor/mcap

for cmd in node npm; do
  command -v "$cmd" > /dev/null || fail "$cmd not found (deploy/setup.sh installs nodejs and npm)"
done
cp "$MCAP_JS/package.json" "$MCAP_JS/package-lock.json" "$WORK/"
(cd "$WORK" && npm ci --no-audit --no-fund --loglevel=error) || fail "npm ci of the MCAP reader failed (see above)"
cp "$MCAP_JS/mcap_check.cjs" "$WORK/"
check() { node "$WORK/mcap_check.cjs" "$@"; }

# 1. A whole run, read indexed.
mkdir -p "$WORK/run"
bench_lockstep "$SC" "$WORK/run" "$(pick_domain 1)" 300 > /dev/null
[ "$BENCH_RC" = 1 ] || fail "short run: exit $BENCH_RC (short.yaml ends at its time limit: 1)"
rec=$WORK/run/out/recording.mcap
check indexed "$rec" > "$WORK/indexed.json" || fail "the recording does not read indexed"
python3 - "$WORK/indexed.json" "$WORK/run/out/digest.json" "$SC" <<'PY' || fail "recording content"
import json, sys
r = json.load(open(sys.argv[1]))
d = json.load(open(sys.argv[2]))
scenario = open(sys.argv[3]).read()
assert r["messages"] == d["recorded_messages"], (r["messages"], d["recorded_messages"])
assert int(r["statistics"]["messageCount"]) == r["messages"], r["statistics"]
assert r["chunks"] >= 2 and r["statistics"]["chunkCount"] == r["chunks"], r["chunks"]
assert r["compression"] == ["zstd"], r["compression"]
assert r["dataSectionCrc"] not in (None, 0), r["dataSectionCrc"]
want = {"lunar/TruthState", "lunar/ImuSample", "lunar/ThrustCommand", "lunar/NavState", "lunar/SimClock"}
topics = set(r["perTopic"])
assert want <= topics, (want - topics)
assert sum(r["perTopic"].values()) == r["messages"]
# every stream of the run digest (topic/source) is in the recording with all its samples
per_topic = {}
for key, st in d["streams"].items():
    topic = key.rsplit("/", 1)[0]
    per_topic[topic] = per_topic.get(topic, 0) + st["samples"]
for topic, n in per_topic.items():
    assert r["perTopic"].get(topic, 0) >= n, (topic, r["perTopic"].get(topic), n)
for c in r["channels"]:
    if c["topic"] == "lunar/monitor/ReferenceTrajectory":  # the monitor's own, JSON
        assert c["messageEncoding"] == "json" and c["schemaEncoding"] == "jsonschema", c
        assert c["schemaName"] == "lunar.monitor.ReferenceTrajectory", c
        continue
    assert c["messageEncoding"] == "cdr" and c["schemaEncoding"] == "omgidl", c
    assert c["schemaName"].startswith("lunar::msg::"), c
# the gravity turn planned at the ignition (10 s): one message
assert r["perTopic"].get("lunar/monitor/ReferenceTrajectory") == 1, r["perTopic"]
assert r["library"].startswith("lunar-monitor "), r["library"]
# log time is sim time (the short run lasts 20 s), publish time the wall clock (after 2020)
assert int(r["firstLogTime"]) >= 0 and int(r["lastLogTime"]) <= 21_000_000_000, (r["firstLogTime"], r["lastLogTime"])
assert int(r["minPublishTime"]) > 1_577_836_800_000_000_000, r["minPublishTime"]
md = [m for m in r["metadata"] if m["name"] == "lunar_run"]
assert len(md) == 1, r["metadata"]
assert md[0]["metadata"]["scenario"] == "short" and md[0]["metadata"]["mode"] == "lockstep", md
assert md[0]["metadata"]["fastdds_version"].startswith("2.9"), md
att = r["attachments"]
assert len(att) == 1 and att[0]["name"] == "short.yaml" and att[0]["mediaType"] == "application/yaml", att
assert att[0]["data"] == scenario, "the attached scenario differs from the file"
print(f"{r['messages']} messages in {r['chunks']} zstd chunks on {len(topics)} topics, all CRCs checked")
PY
pass "indexed recording: $(json "$WORK/indexed.json" "j['messages']") messages, $(json "$WORK/indexed.json" "j['chunks']") chunks"

# 2. Every cut of that file gives exactly the messages of its complete chunks.
check cuts "$rec" > "$WORK/cuts.json" || fail "a cut of the recording gave the wrong messages"
pass "cuts: $(cat "$WORK/cuts.json")"

# 3. The monitor killed mid-run (SIGKILL once it wrote two chunks).
mkdir -p "$WORK/bin-kill"
for s in plant imu guidance; do ln -sf "$BIN/lunar-$s" "$WORK/bin-kill/lunar-$s"; done
cat > "$WORK/bin-kill/lunar-monitor" <<SH
#!/usr/bin/env bash
out=.
args=("\$@")
for ((i = 0; i < \${#args[@]}; ++i)); do [ "\${args[i]}" = --out ] && out=\${args[i+1]}; done
"$BIN/lunar-monitor" "\$@" &
child=\$!
for _ in \$(seq 1200); do
  size=\$(stat -c %s "\$out/recording.mcap" 2>/dev/null || echo 0)
  [ "\$size" -gt 400000 ] && break
  sleep 0.05
done
kill -9 \$child
wait \$child
SH
chmod +x "$WORK/bin-kill/lunar-monitor"
sed -e 's/^duration_s: 20/duration_s: 600/' -e "s|^flight: ../flight/|flight: $HERE/flight/|" "$SC" > "$WORK/long.yaml"
rc=0
timeout 200 "$BIN/lunar-bench" run "$WORK/long.yaml" --quiet --domain "$(pick_domain 2)" --bin-dir "$WORK/bin-kill" \
  --out "$WORK/kill" --json "$WORK/kill.json" > "$WORK/kill.stdout" 2>&1 || rc=$?
[ "$rc" = 3 ] || { cat "$WORK/kill.stdout"; fail "killed monitor: exit $rc"; }
json "$WORK/kill.json" "j['message']" | grep -q "lunar-monitor .* died with exit code 137" ||
  fail "killed monitor not named: $(json "$WORK/kill.json" "j['message']")"
check stream "$WORK/kill/recording.mcap" > "$WORK/killed.json" || fail "the killed monitor's recording does not read"
python3 - "$WORK/killed.json" <<'PY' || fail "killed monitor's recording"
import json, sys
r = json.load(open(sys.argv[1]))
assert not r["footer"], "a killed monitor cannot have closed its file"
assert r["messages"] > 1000, r
assert "lunar/TruthState" in r["perTopic"], r["perTopic"]
PY
pass "killed monitor: $(json "$WORK/killed.json" "j['messages']") messages read to the last complete chunk"

# 4. A disk that fills up mid-run: the recording on a 512 KiB tmpfs.
[ "$(id -u)" = 0 ] || fail "the full-disk case mounts a tmpfs: run as root (CI does)"
mkdir -p "$WORK/full/out" "$WORK/tmpfs"
mount -t tmpfs -o size=512k lunar-recording-test "$WORK/tmpfs" || fail "cannot mount a tmpfs on $WORK/tmpfs"
trap 'umount "$WORK/tmpfs" 2>/dev/null || true' EXIT
ln -s "$WORK/tmpfs/recording.mcap" "$WORK/full/out/recording.mcap"
rc=0
timeout 200 "$BIN/lunar-bench" run "$WORK/long.yaml" --quiet --domain "$(pick_domain 3)" \
  --out "$WORK/full/out" --json "$WORK/full.json" > "$WORK/full.stdout" 2>&1 || rc=$?
[ "$rc" = 3 ] || { cat "$WORK/full.stdout"; fail "full disk: exit $rc"; }
msg=$(json "$WORK/full.json" "j['message']")
echo "$msg" | grep -q "monitor" || fail "full disk: the monitor not named: $msg"
grep -q "recording failed: $WORK/full/out/recording.mcap: write: No space left on device" "$WORK/full/out/logs/monitor.log" ||
  { tail -5 "$WORK/full/out/logs/monitor.log"; fail "full disk: the monitor's log does not name the file and the reason"; }
[ "$(json "$WORK/full.json" "[p['exit_code'] for p in j['processes'] if p['name'] == 'monitor'][0]")" = 3 ] ||
  fail "full disk: monitor exit $(json "$WORK/full.json" "j['processes']")"
assert_all_gone $(pids_of "$WORK/full.json")
pass "full disk: run failed (exit 3): $msg"
