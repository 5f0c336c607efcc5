#!/usr/bin/env bash
# Soak test (issue 15, not in CI): N consecutive short lockstep benches (default 200, the 20 s
# scenario of the integration tests, every run a full multi-process bench), each on the same DDS
# domain as the one before it, so that whatever a run leaves behind (a process, a shared-memory
# file) meets the next one. Every run is classified:
#   completed: V  exit 0 or 1, the run flown to its end with verdict V (the 20 s open-loop
#                 scenario ends in flight: no_touchdown, its limits unmet, exit 1)
#   bad-input     exit 2
#   service: ...  exit 3, by the summary's message (a service that died, missed discovery, stalled)
#   signal N      the bench itself died of a signal
#   hang          no end within the bound (the scenario's limit + 120 s): killed, counted
# and after each run: a process of it still alive ("left-running"), or a Fast DDS shared-memory
# file no live process holds ("orphan-shm"), is counted too. A failure whose summary names no
# cause is "unnamed".
#
#   tests/soak/soak.sh [N] [BIN_DIR] [WORK]      (defaults: 200, build-flight/bin, /tmp/lunar-soak)
# Writes WORK/soak.json ({runs, causes: {cause: count}, wall_s: {p50, max}, hangs, unnamed}) and a
# table; exits 0 when there was no hang, nothing left running, no orphan file and no unnamed
# failure (failures with their cause are reported, not fatal: they are what the soak counts).
TESTS=$(cd "$(dirname "$0")/.." && pwd)
source "$TESTS/integration/lib.sh"  # orphan_shm
set +e -uo pipefail                 # a failing run is counted, not the soak's end
N=${1:-200}
BIN=$(realpath "${2:-$TESTS/../build-flight/bin}")
WORK=${3:-/tmp/lunar-soak}
SC=$TESTS/integration/scenarios/short.yaml
export LUNAR_DDS_PROFILES=${LUNAR_DDS_PROFILES:-$TESTS/../deploy/profiles/lunar.xml}
[ -x "$BIN/lunar-bench" ] || { echo "soak: no lunar-bench in $BIN" >&2; exit 2; }
rm -rf "$WORK" && mkdir -p "$WORK"
domain=$(( $$ % 100 + 20 ))
bound_s=140  # the 20 s scenario: the bench's own limit (120 s) + 20 s
shm_before=$(ls /dev/shm | sort)
: > "$WORK/runs.tsv"
echo "soak: $N runs of $SC on domain $domain, $BIN, out $WORK"
for i in $(seq -w 1 "$N"); do
  d=$WORK/$i
  mkdir -p "$d"
  t0=$(date +%s%N)
  timeout -k 10 "$bound_s" "$BIN/lunar-bench" run "$SC" --lockstep --quiet --no-live --domain "$domain" \
    --out "$d/out" --json "$d/run.json" > "$d/bench.log" 2>&1
  rc=$?
  wall=$(( ($(date +%s%N) - t0) / 1000000 ))
  case $rc in
    0 | 1)
      # completed: the scenario's verdict (the 20 s open-loop scenario ends in flight: no_touchdown)
      cause="completed: $(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['verdict'])" "$d/run.json" 2> /dev/null)"
      ;;
    2) cause=bad-input ;;
    3)
      msg=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1])).get('message',''))" "$d/run.json" 2> /dev/null)
      if [ -n "$msg" ]; then
        # the cause without its run-specific numbers (pids, times)
        cause="service: $(echo "$msg" | sed -E 's/[0-9]+(\.[0-9]+)?/N/g' | cut -c1-90)"
      else
        cause=unnamed
      fi
      ;;
    124 | 137) cause=hang ;;
    *) cause="signal $((rc - 128))" ;;
  esac
  # what the run left: its processes, its shared-memory files
  left=""
  if [ -s "$d/run.json" ]; then
    for p in $(python3 -c "import json,sys; print(' '.join(str(p['pid']) for p in json.load(open(sys.argv[1]))['processes'] if p.get('pid')))" "$d/run.json" 2> /dev/null); do
      kill -0 "$p" 2> /dev/null && left="$left $p"
    done
  fi
  [ -n "$left" ] && { echo -e "$i\tleft-running\t0\t$left" >> "$WORK/runs.tsv"; kill -KILL $left 2> /dev/null; }
  # looked at twice, 2 s apart, when the first look finds one: a process of another test beside
  # the soak that is just leaving has closed its files but not yet removed them
  orphans=$(orphan_shm "$shm_before" "$domain")
  [ -n "$orphans" ] && echo -e "$i\torphan-shm\t0\t$(echo $orphans)" >> "$WORK/runs.tsv"
  echo -e "$i\t$cause\t$wall\t" >> "$WORK/runs.tsv"
  printf '\r%s/%s  %-60s' "$i" "$N" "$cause"
  case $cause in completed:*) rm -rf "$d/out" ;; esac  # keep the failures' outputs only
done
echo
python3 - "$WORK" <<'PY'
import collections, json, statistics, sys
work = sys.argv[1]
rows = [l.rstrip("\n").split("\t") for l in open(f"{work}/runs.tsv") if l.strip()]
runs = [r for r in rows if r[1] not in ("left-running", "orphan-shm")]
causes = collections.Counter(r[1] for r in rows)
walls = [int(r[2]) / 1000 for r in runs]
out = {"runs": len(runs), "causes": dict(causes.most_common()),
       "wall_s": {"p50": statistics.median(walls), "max": max(walls)},
       "hangs": causes.get("hang", 0), "unnamed": causes.get("unnamed", 0),
       "left_running": causes.get("left-running", 0), "orphan_shm": causes.get("orphan-shm", 0),
       "failed_runs": {r[1]: [x[0] for x in runs if x[1] == r[1]] for r in runs if not r[1].startswith("completed")}}
json.dump(out, open(f"{work}/soak.json", "w"), indent=1)
print(f"{'cause':70s} runs")
for c, n in causes.most_common():
    print(f"{c:70s} {n}")
print(f"wall per run: p50 {out['wall_s']['p50']:.1f} s, max {out['wall_s']['max']:.1f} s")
bad = out["hangs"] + out["unnamed"] + out["left_running"] + out["orphan_shm"]
print("soak: " + ("PASS" if bad == 0 else "FAIL") + f": {out['hangs']} hangs, {out['unnamed']} unnamed failures, "
      f"{out['left_running']} runs left processes, {out['orphan_shm']} left shared-memory files")
sys.exit(0 if bad == 0 else 1)
PY
