#!/usr/bin/env bash
# The live stream's cost to the bench, measured side by side in one invocation: the same lockstep
# scenario with 0, 1 and 3 clients that subscribe to every topic and decode every message, and
# with 1 client that stops reading (slow: thinned by the monitor), plus the stream's latency
# (TruthState from the monitor's DDS receipt, the recording's publish time, to a client's
# arrival). Prints one JSON document.
#   tests/bench/bench_live.sh BIN_DIR SCENARIO WORK [DOMAIN]
set -euo pipefail
BIN=$(cd "$1" && pwd)
SC=$2
WORK=$3
DOMAIN=${4:-61}
HERE=$(cd "$(dirname "$0")" && pwd)
JS=$HERE/../monitor/live
mkdir -p "$WORK"
cp "$JS/package.json" "$JS/package-lock.json" "$JS/live_check.cjs" "$WORK/"
[ -d "$WORK/node_modules" ] || (cd "$WORK" && npm ci --no-audit --no-fund --loglevel=error) >&2
run() {  # run NAME CLIENTS [slow]
  local name=$1 n=$2 kind=${3:-} d=$WORK/$1 pids=() i url
  rm -rf "$d" && mkdir -p "$d"
  "$BIN/lunar-bench" run "$SC" --lockstep --quiet --domain "$DOMAIN" --live-port 0 --out "$d/out" --json "$d/run.json" \
    > "$d/bench.log" 2>&1 &
  local bench=$!
  if [ "$n" -gt 0 ]; then
    for _ in $(seq 600); do [ -s "$d/out/live.json" ] && break; sleep 0.05; done
    url=$(python3 -c "import json; print(json.load(open('$d/out/live.json'))['url'])")
    for i in $(seq "$n"); do
      node "$WORK/live_check.cjs" count "$url" "$d/client$i.json" $kind > "$d/client$i.log" 2>&1 &
      pids+=($!)
    done
  fi
  wait "$bench" || true
  for p in "${pids[@]}"; do
    if [ "$kind" = slow ]; then kill "$p" 2>/dev/null || true; fi
    wait "$p" || true
  done
}
run none 0
run one 1
run three 3
run slow 1 slow
python3 - "$WORK" <<'PY' > "$WORK/summary.json"
import json, os, subprocess, sys
w = sys.argv[1]
res = {"benchmark": "live_stream", "runs": {}}
for name in ("none", "one", "three", "slow"):
    run = json.load(open(f"{w}/{name}/run.json"))
    d = json.load(open(f"{w}/{name}/out/digest.json"))
    r = {"real_time_factor": run["real_time_factor"], "wall_time_s": run["wall_time_s"], "verdict": run["verdict"],
         "digest": run["digest"], "live": d.get("live", {})}
    clients = sorted(f for f in os.listdir(f"{w}/{name}") if f.startswith("client") and f.endswith(".json"))
    r["client_messages"] = [json.load(open(f"{w}/{name}/{c}"))["messages"] for c in clients]
    if name == "one":
        lat = subprocess.run(["node", f"{w}/live_check.cjs", "latency", f"{w}/{name}/client1.json",
                              f"{w}/{name}/out/recording.mcap"], capture_output=True, text=True, check=True)
        r["latency"] = json.loads(lat.stdout)
    res["runs"][name] = r
base = res["runs"]["none"]["real_time_factor"]
res["rtf_ratio_to_no_client"] = {k: v["real_time_factor"] / base for k, v in res["runs"].items()}
res["same_digest"] = len({v["digest"] for v in res["runs"].values()}) == 1
print(json.dumps(res, indent=1))
PY
cat "$WORK/summary.json"
