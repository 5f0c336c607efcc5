#!/usr/bin/env bash
# GIVEN deploy/scenarios/paper-open-loop.yaml (the paper's Table 1 state, plant in paper mode,
# guidance flying the constant-N gravity turn open loop) WHEN it runs on the multi-process bench in
# lockstep THEN OUT/trajectory.csv holds one row per whole degree of alpha with the columns of
# lunar-traj solve, the bench's trajectory_error_pct limit passes (exit 0, verdict no_touchdown as
# the scenario expects), and an independent comparison with `lunar-traj solve --method numerical`
# agrees within 0.1 % of each column's range (1 m where a column is zero).
source "$(dirname "$0")/lib.sh"
BIN=$1
WORK=$2
rm -rf "$WORK" && mkdir -p "$WORK"
D=$(pick_domain 23)
SC="$HERE/../../deploy/scenarios/paper-open-loop.yaml"
bench_lockstep "$SC" "$WORK" "$D" 500
[ "$BENCH_RC" = 0 ] || fail "lunar-bench exited $BENCH_RC (expected 0: verdict no_touchdown and every limit passed)"
assert_all_gone $(pids_of "$WORK/run.json")
[ "$(json "$WORK/run.json" "j['verdict']")" = no_touchdown ] || fail "verdict $(json "$WORK/run.json" "j['verdict']")"
[ "$(json "$WORK/run.json" "[l['name'] for l in j['limits']]")" = "['trajectory_error_pct']" ] || fail "limits missing"
pass "bench: trajectory_error_pct $(json "$WORK/run.json" "j['limits'][0]['value']") % <= 0.1"
CSV="$WORK/out/trajectory.csv"
[ "$(head -1 "$CSV")" = "alpha_deg,t_s,u_mps,y_m,x_m,c_m" ] || fail "header of $CSV: $(head -1 "$CSV")"
"$BIN/lunar-traj" solve --method numerical --N 4 --g 1.623 --u0 1688 --alpha0-deg 90 --y0-m 100000 --psi-deg 0 \
  --alpha-step-deg 1 --format csv > "$WORK/reference.csv"
python3 - "$CSV" "$WORK/reference.csv" <<'PY'
import csv, sys
flown = [list(map(float, r)) for r in list(csv.reader(open(sys.argv[1])))[1:]]
ref = {round(float(r[0]), 6): list(map(float, r)) for r in list(csv.reader(open(sys.argv[2])))[1:]}
alphas = [r[0] for r in flown]
assert alphas == [float(a) for a in range(90, 90 - len(alphas), -1)], f"not one row per whole degree: {alphas[:5]}..."
assert len(flown) >= 85, f"only {len(flown)} rows"
names = ["t_s", "u_mps", "y_m", "x_m", "c_m"]
worst = []
for c in range(1, 6):
    col = [ref[r[0]][c] for r in flown]
    span = max(col) - min(col)
    err = max(abs(r[c] - ref[r[0]][c]) for r in flown)
    ok = err <= (0.001 * span if span > 0 else 1.0)
    worst.append((names[c - 1], err, span, ok))
    print(f"  {names[c-1]}: max |flown - numerical| = {err:.4g} over a range of {span:.6g}: {'ok' if ok else 'TOO LARGE'}")
sys.exit(0 if all(w[3] for w in worst) else 1)
PY
pass "trajectory.csv ($(($(wc -l < "$CSV") - 1)) rows) agrees with lunar-traj solve --method numerical"
