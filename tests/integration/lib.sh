# Helpers of the integration tests (sourced). Every process a test starts is stopped by PID.
set -euo pipefail
HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
fail() { echo "FAIL: $*" >&2; exit 1; }
pass() { echo "PASS: $*"; }
# json FILE EXPR: evaluates a Python expression on the JSON document j.
json() { python3 -c "import json,sys; j=json.load(open(sys.argv[1])); print($2)" "$1"; }
# A domain id of its own for each test run, so tests side by side never meet.
pick_domain() { echo $(( ($$ + ${1:-0}) % 150 + 20 )); }
# Fails when any of the pids is still alive.
assert_all_gone() {
  for p in "$@"; do
    if kill -0 "$p" 2>/dev/null; then fail "process $p is still running"; fi
  done
}
pids_of() { json "$1" "' '.join(str(p['pid']) for p in j['processes'] if p['pid'])"; }
# Fast DDS shared-memory files that no live process maps or holds open (left behind).
orphan_shm() {
  local before=$1 n
  for n in $(comm -13 <(echo "$before") <(ls /dev/shm | sort) | grep -E "fastrtps|fast_datasharing" || true); do
    if ! grep -qs "/dev/shm/$n" /proc/[0-9]*/maps && ! ls -l /proc/[0-9]*/fd 2>/dev/null | grep -q "/dev/shm/$n"; then
      echo "$n"
    fi
  done
}
# bench_lockstep SCENARIO WORK DOMAIN SECONDS: one lockstep run of $BIN/lunar-bench with its JSON
# in WORK/run.json and its output in WORK/out; prints its log, its exit code in BENCH_RC.
bench_lockstep() {
  set +e
  timeout "$4" "$BIN/lunar-bench" run "$1" --lockstep --domain "$3" --json "$2/run.json" --out "$2/out" --quiet \
    > "$2/bench.log" 2>&1
  BENCH_RC=$?
  set -e
  cat "$2/bench.log"
}
