#!/usr/bin/env bash
# lunar-traj solve/compare: exact columns, one row per alpha plus the limit row, the four methods,
# JSON output, and bad options rejected with exit 2 and one line naming the option and range.
set -euo pipefail
BIN=$1
fail() { echo "FAIL: $*" >&2; exit 1; }
for m in numerical lambert conventional advanced; do
  out=$("$BIN/lunar-traj" solve --method "$m")
  [ "$(echo "$out" | head -1)" = "alpha_deg,t_s,u_mps,y_m,x_m,c_m" ] || fail "$m: header"
  [ "$(echo "$out" | wc -l)" = 92 ] || fail "$m: $(echo "$out" | wc -l) lines, expected header + 90 + limit"
  [ "$(echo "$out" | sed -n 2p | cut -d, -f1)" = 90 ] || fail "$m: first row"
  [ "$(echo "$out" | tail -1 | cut -d, -f1)" = 0 ] || fail "$m: limit row"
  echo "$out" | tail -1 | python3 -c "import sys; r=[float(v) for v in sys.stdin.read().split(',')]; assert all(v == v for v in r) and r[1] > 0 and r[2] < 1, r" \
    || fail "$m: limit row not finite"
  echo "ok $m: end $(echo "$out" | tail -1)"
done
"$BIN/lunar-traj" solve --method advanced --tau 2 --format json | python3 -c "import json,sys; j=json.load(sys.stdin); assert len(j) == 91 and set(j[0]) == {'alpha_deg','t_s','u_mps','y_m','x_m','c_m'}" \
  || fail "json output"
"$BIN/lunar-traj" compare --alpha-step-deg 10 | grep -q "^numerical," || fail "compare: no end-state table"
for bad in "solve --N 1.5" "solve --N 1.623" "solve --alpha0-deg 0" "solve --alpha0-deg 180" "solve --alpha-step-deg 0" \
           "solve --alpha-step-deg -1" "solve --method fancy" "solve --N abc"; do
  rc=0
  msg=$("$BIN/lunar-traj" $bad 2>&1 >/dev/null) || rc=$?
  [ "$rc" = 2 ] || fail "'$bad': exit $rc"
  [ "$(echo "$msg" | wc -l)" = 1 ] || fail "'$bad': more than one line: $msg"
  opt=$(echo "$bad" | awk '{print $2}')
  echo "$msg" | grep -q -- "$opt" || fail "'$bad': message does not name $opt: $msg"
  echo "ok '$bad': $msg"
done
# target: the paper's 100 km orbit needs about 2.7 m/s^2; far away means wait, close means next orbit.
far=$("$BIN/lunar-traj" target --altitude-m 100000 --speed-mps 1633 --alpha-deg 90 --range-m 900000 --format json)
echo "$far" | python3 -c "import json,sys; j=json.load(sys.stdin); assert j['verdict'] == 'too far: wait' and 2.5 < j['N_mps2'] < 2.9, j" \
  || fail "target far: $far"
burn=$(echo "$far" | python3 -c "import json,sys; print(json.load(sys.stdin)['burn_range_m'])")
"$BIN/lunar-traj" target --altitude-m 100000 --speed-mps 1633 --alpha-deg 90 --range-m "$burn" | grep -q "verdict: ignite" \
  || fail "target at the burn range does not ignite"
"$BIN/lunar-traj" target --altitude-m 100000 --speed-mps 1633 --alpha-deg 90 --range-m 100000 | grep -q "next orbit" \
  || fail "target close: not next orbit"
rc=0; msg=$("$BIN/lunar-traj" target --altitude-m 100000 --speed-mps 1633 --alpha-deg 90 --range-m -5 2>&1) || rc=$?
[ "$rc" = 2 ] && echo "$msg" | grep -q -- "--range-m" || fail "target bad range: $rc $msg"
echo "ok target: far -> wait, at burn range -> ignite, close -> next orbit"
# figures: Figs. 4(a)-(d), 5-9 and 10(a)-(d), each as PNG and SVG, plotted by gnuplot.
figs=$(mktemp -d)
"$BIN/lunar-traj" figures --out "$figs" || fail "figures: exit $?"
n_png=$(ls "$figs"/fig*.png | wc -l)
n_svg=$(ls "$figs"/fig*.svg | wc -l)
[ "$n_png" = 13 ] && [ "$n_svg" = 13 ] || fail "figures: $n_png PNG and $n_svg SVG files, expected 13 each"
for f in "$figs"/fig*.png; do head -c 8 "$f" | od -An -c | grep -q 'P   N   G' || fail "$f is not a PNG"; done
for f in "$figs"/fig*.svg; do grep -q "<svg" "$f" || fail "$f is not an SVG"; done
grep -q "altitude y \[km\]" "$figs/fig4d_altitude.svg" || fail "fig4d: no labelled axis"
rm -rf "$figs"
rc=0; "$BIN/lunar-traj" figures --out /tmp/never --N 1 2>/dev/null || rc=$?
[ "$rc" = 2 ] || fail "figures --N 1: exit $rc"
echo "ok figures: 13 PNG + 13 SVG"
echo "PASS: lunar-traj CLI"
