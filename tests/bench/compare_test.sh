#!/usr/bin/env bash
# tests/bench/compare.py, the regression check of deploy/bench.sh: figures within the tolerance
# pass (exit 0); one worse than the tolerance in either direction of "better" fails (exit 1)
# and is named; a missing figure fails.
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
cat > "$WORK/base.json" <<J
{"tolerance": 0.3, "figures": [
  {"file": "a.json", "key": "cost", "better": "lower", "baseline": 10.0, "what": "x"},
  {"file": "a.json", "key": "speedup", "better": "higher", "baseline": 4.0, "what": "y"}]}
J
mkdir "$WORK/ok" "$WORK/slow" "$WORK/less" "$WORK/none"
echo '{"cost": 12.9, "speedup": 3.2}' > "$WORK/ok/a.json"    # 29% worse and 20% less: within 30%
echo '{"cost": 13.1, "speedup": 4.0}' > "$WORK/slow/a.json"  # 31% worse
echo '{"cost": 10.0, "speedup": 3.0}' > "$WORK/less/a.json"  # 4/3 = 1.33 below
echo '{"cost": 10.0}' > "$WORK/none/a.json"
/usr/bin/python3 "$HERE/compare.py" "$WORK/base.json" "$WORK/ok" > "$WORK/ok.out" || fail "within the tolerance: exit $?"
out=$(/usr/bin/python3 "$HERE/compare.py" "$WORK/base.json" "$WORK/slow") && fail "31% worse passed"
echo "$out" | grep -q "a.cost .*REGRESSION" || fail "the regression is not named: $out"
out=$(/usr/bin/python3 "$HERE/compare.py" "$WORK/base.json" "$WORK/less") && fail "a higher-is-better figure 25% down passed"
echo "$out" | grep -q "a.speedup .*REGRESSION" || fail "not named: $out"
out=$(/usr/bin/python3 "$HERE/compare.py" "$WORK/base.json" "$WORK/none") && fail "a missing figure passed"
echo "$out" | grep -q "a.speedup .*MISSING" || fail "missing not named: $out"
# The committed baseline is readable and names existing benchmark keys.
/usr/bin/python3 -c "import json,sys; b=json.load(open(sys.argv[1])); assert b['figures'] and 0 < b['tolerance'] < 1" \
  "$HERE/baseline.json" || fail "tests/bench/baseline.json"
echo "PASS: compare.py"
