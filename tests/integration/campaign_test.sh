#!/usr/bin/env bash
# lunar-bench campaign on the shipped smoke campaign (deploy/campaigns/smoke.yaml: ten flights from
# the terminal gate, each a full multi-process bench in lockstep), two at once:
#   1. it ends 0 and says so; junit.xml read by an independent parser (Debian's python3-junitparser)
#      has one passing testcase per run; runs.csv has a row per run whose parameters are those of
#      the run's resolved scenario; report.html has its plots (gnuplot SVG) and links every run;
#   2. every declared dispersion changed what it names: each run's services report (read back from
#      their configured state) the value drawn, and those values differ from run to run and from
#      the base scenario;
#   3. one run's scenario.yaml, flown alone by lunar-bench run, gives the identical touchdown; a
#      --secure campaign's run (DDS Security, one set of certificates for the campaign) too; --resume
#      refuses to go on a campaign flown plain with --secure, or the other way round (exit 2);
#   4. --resume flies nothing again; a bench that crashes (a wrapper that kills itself for one run)
#      or hangs (killed after --hang-after-s, nothing of it left) is recorded as an error with its
#      reason, and the campaign goes on;
#   5. SIGINT stops the campaign, writes the reports of what finished (exit 130), and --resume
#      flies the rest;
#   6. a bad campaign file: exit 2 and one line naming the file, the field, the value and the bound.
#   tests/integration/campaign_test.sh BIN_DIR WORK SOURCE_DIR
source "$(dirname "$0")/lib.sh"
BIN=$1
WORK=$2
SRC=$3
rm -rf "$WORK" && mkdir -p "$WORK"
CAMPAIGN=$SRC/deploy/campaigns/smoke.yaml
base=$(( $(pick_domain 7) % 100 + 120 ))  # domains base, base + 1 (two jobs)

# 1. the campaign
rc=0
"$BIN/lunar-bench" campaign "$CAMPAIGN" --out "$WORK/smoke" --jobs 2 --domain-base "$base" \
  > "$WORK/campaign.out" 2> "$WORK/campaign.err" || rc=$?
cat "$WORK/campaign.err" "$WORK/campaign.out"
[ "$rc" = 0 ] || fail "the smoke campaign exited $rc"
grep -q "^campaign smoke: 10 of 10 runs, 10 passed, 0 failed, 0 errors" "$WORK/campaign.out" ||
  fail "the campaign did not report 10 passes"

/usr/bin/python3 - "$WORK/smoke" "$SRC/deploy/scenarios/terminal-gate.yaml" <<'PY' || fail "campaign reports"
import csv, json, os, sys, yaml
import junitparser
out, base_file = sys.argv[1], sys.argv[2]
base = yaml.safe_load(open(base_file))
# junit.xml, by an independent reader
xml = junitparser.JUnitXml.fromfile(f"{out}/junit.xml")
suites = list(xml) if isinstance(xml, junitparser.JUnitXml) else [xml]
assert len(suites) == 1, suites
s = suites[0]
cases = list(s)
assert s.tests == 10 and s.failures == 0 and s.errors == 0, (s.tests, s.failures, s.errors)
assert len(cases) == 10 and all(c.is_passed for c in cases), [c.name for c in cases if not c.is_passed]
assert sorted(c.name.split()[1] for c in cases) == [f"{i:04d}" for i in range(10)], [c.name for c in cases]
assert all(c.classname == "campaign.smoke" and c.time > 0 for c in cases)
# runs.csv against each run's resolved scenario
rows = list(csv.DictReader(open(f"{out}/runs.csv")))
assert len(rows) == 10, len(rows)
fields = ["vehicle.max_thrust_N", "start.altitude_m", "start.speed_mps", "vehicle.isp_s", "vehicle.dry_mass_kg",
          "sensors.altimeter_bias_m"]
def at(d, path):
    for k in path.split("."):
        d = d[k]
    return float(d)
seen = {f: set() for f in fields}
for r in rows:
    sc = yaml.safe_load(open(f"{out}/runs/{r['run']}/scenario.yaml"))
    assert r["status"] == "pass" and r["verdict"] == "landed", r
    assert int(r["seed"]) == sc["seed"], (r["seed"], sc["seed"])
    res = json.load(open(f"{out}/runs/{r['run']}/result.json"))
    for f in fields:
        v = float(r[f])
        assert v == at(sc, f), (r["run"], f, v, at(sc, f))
        # 2. what the services applied, read back from their state
        svc = "imu" if f.startswith("sensors.") else "plant"
        applied = res["applied"][svc][f]
        assert abs(applied - v) <= 1e-9 * max(1.0, abs(v)), (r["run"], f, applied, v)
        seen[f].add(round(applied, 9))
    assert float(r["touchdown.vertical_speed_mps"]) <= 2.0, r
    assert float(r["touchdown.propellant_left_kg"]) >= 50, r
for f in fields:
    want = 2 if f == "vehicle.max_thrust_N" else 10  # the sweep's two values; a draw per run
    assert len(seen[f]) == want, (f, seen[f])
    if f != "sensors.altimeter_bias_m" and f != "vehicle.max_thrust_N":
        assert at(base, f) not in seen[f], (f, "a run flew the base scenario's value")
html = open(f"{out}/report.html").read()
assert html.count("<svg") >= 4, html.count("<svg")  # dispersion, two histograms, the sweep
for i in range(10):
    assert f'href="runs/{i:04d}/out/recording.mcap"' in html, i
st = json.load(open(f"{out}/campaign.json"))
assert st["pass"] == 10 and st["pass_rate"] == 1.0 and st["touchdowns"] == 10, st
print(f"junit: {s.tests} testcases, all passed; touchdown vertical speed p50 {st['vertical_speed_mps']['p50']:.3f} "
      f"p99 {st['vertical_speed_mps']['p99']:.3f} m/s, propellant left p1 {st['propellant_left_kg']['p1']:.1f} kg, "
      f"{st['runs_per_minute']:.1f} runs/min")
PY

# 3. one run alone, from its folder: the identical touchdown
rc=0
"$BIN/lunar-bench" run "$WORK/smoke/runs/0003/scenario.yaml" --lockstep --quiet --no-live --domain "$base" \
  --out "$WORK/replay" --json "$WORK/replay.json" > "$WORK/replay.log" 2>&1 || rc=$?
[ "$rc" = 0 ] || { cat "$WORK/replay.log"; fail "run 0003 alone exited $rc"; }
/usr/bin/python3 - "$WORK/smoke/runs/0003/run.json" "$WORK/replay.json" <<'PY' || fail "replay of run 0003"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
assert a["touchdown"] == b["touchdown"], (a["touchdown"], b["touchdown"])
assert a["digest"] == b["digest"], (a["digest"], b["digest"])
print(f"run 0003 alone: the same touchdown ({a['touchdown']['vertical_speed_mps']:.4f} m/s) and digest {a['digest']}")
PY

# 3b. --secure: every flight under DDS Security with the campaign's one set of certificates (made
# in OUT/security): run 0000 again, the same touchdown and digest as plain
rc=0
"$BIN/lunar-bench" campaign "$CAMPAIGN" --out "$WORK/secure" --limit 1 --secure --domain-base "$base" --quiet \
  > "$WORK/secure.out" 2>&1 || rc=$?
[ "$rc" = 0 ] || { cat "$WORK/secure.out"; fail "the secure campaign exited $rc"; }
[ -s "$WORK/secure/security/governance.p7s" ] && [ -s "$WORK/secure/security/permissions-plant.p7s" ] ||
  fail "the secure campaign made no certificates in OUT/security"
grep -q "DDS Security: every participant secured with the files of $WORK/secure/security" \
  "$WORK/secure/runs/0000/bench.log" || fail "the secure campaign's run was not given the campaign's certificates"
/usr/bin/python3 - "$WORK/smoke/runs/0000/run.json" "$WORK/secure/runs/0000/run.json" <<'PY' || fail "secure run 0000"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
assert a["secure"] is False and b["secure"] is True, (a["secure"], b["secure"])
assert a["touchdown"] == b["touchdown"], (a["touchdown"], b["touchdown"])
assert a["digest"] == b["digest"], (a["digest"], b["digest"])
print(f"run 0000 in a --secure campaign: the same touchdown and digest {b['digest']}")
PY
# --resume keeps a finished flight only under the same security: either way round, exit 2, one line
for case in "secure::with --secure; give --secure again" "smoke:--secure:without --secure; resume without it"; do
  IFS=: read -r dir flag said <<< "$case"
  rc=0
  "$BIN/lunar-bench" campaign "$CAMPAIGN" --out "$WORK/$dir" --resume $flag --domain-base "$base" --quiet \
    > "$WORK/mixed.out" 2>&1 || rc=$?
  [ "$rc" = 2 ] && [ "$(wc -l < "$WORK/mixed.out")" = 1 ] &&
    grep -q "^lunar-bench campaign: --resume: run 0000 was flown $said (or" "$WORK/mixed.out" ||
    fail "--resume ${flag:-without --secure} of the $dir campaign: exit $rc, $(cat "$WORK/mixed.out")"
done

# 4. --resume: nothing to fly again
"$BIN/lunar-bench" campaign "$CAMPAIGN" --out "$WORK/smoke" --jobs 2 --domain-base "$base" --resume \
  > "$WORK/resume.out" 2> "$WORK/resume.err" || fail "--resume exited $?: $(cat "$WORK/resume.err")"
grep -q "10 runs (10 done before, 0 to fly)" "$WORK/resume.err" || fail "--resume flew again: $(cat "$WORK/resume.err")"
grep -q "^campaign smoke: 10 of 10 runs, 10 passed" "$WORK/resume.out" || fail "--resume lost results"

# a bench that crashes for one run: an error with its reason, the others go on
wrapped_bench "$BIN" "$WORK/crashbin" <<EOF
#!/usr/bin/env bash
case "\$2" in
  */crash/runs/0001/scenario.yaml) echo "about to crash" >&2; kill -SEGV \$\$ ;;
  */hang/runs/0000/scenario.yaml) echo "about to hang" >&2; echo \$\$ > "$WORK/hang.pid"; exec sleep 600 ;;
esac
exec "$BIN/lunar-bench" "\$@"
EOF
sed -e 's/^runs: 5/runs: 1/' -e 's/^name: smoke/name: crash/' -e "s|^base: \.\./|base: $SRC/deploy/|" "$CAMPAIGN" \
  > "$WORK/crash.yaml"
rc=0
"$BIN/lunar-bench" campaign "$WORK/crash.yaml" --out "$WORK/crash" --jobs 2 --domain-base "$base" \
  --bin-dir "$WORK/crashbin" > "$WORK/crash.out" 2> "$WORK/crash.err" || rc=$?
cat "$WORK/crash.out"
[ "$rc" = 1 ] || fail "a campaign with a crashed run exited $rc (1 expected)"
grep -q "^campaign crash: 2 of 2 runs, 1 passed, 0 failed, 1 errors" "$WORK/crash.out" || fail "crash campaign tally"
grep -q "^  run 0001 error: the bench died of signal 11 (Segmentation fault); its log ends: about to crash" \
  "$WORK/crash.out" || fail "the crashed run's reason"
/usr/bin/python3 -c "
import junitparser, sys
s = list(junitparser.JUnitXml.fromfile(sys.argv[1]))[0]
assert s.errors == 1 and s.tests == 2, (s.errors, s.tests)
bad = [c for c in s if not c.is_passed][0]
assert bad.result[0].message.startswith('the bench died of signal 11'), bad.result[0].message
" "$WORK/crash/junit.xml" || fail "the crashed run in junit.xml"

# a bench that hangs: killed after --hang-after-s, an error, and nothing of it left running
sed -e 's/^name: crash/name: hang/' "$WORK/crash.yaml" > "$WORK/hang.yaml"
rc=0
"$BIN/lunar-bench" campaign "$WORK/hang.yaml" --out "$WORK/hang" --jobs 2 --domain-base "$base" --hang-after-s 8 \
  --bin-dir "$WORK/crashbin" > "$WORK/hang.out" 2> "$WORK/hang.err" || rc=$?
cat "$WORK/hang.out"
[ "$rc" = 1 ] || fail "a campaign with a hung run exited $rc (1 expected)"
grep -q "^  run 0000 error: hung: no end after 8 s of wall time (--hang-after-s): killed" "$WORK/hang.out" ||
  fail "the hung run's reason"
grep -q "^campaign hang: 2 of 2 runs, 1 passed, 0 failed, 1 errors" "$WORK/hang.out" || fail "hang campaign tally"
hung=$(cat "$WORK/hang.pid")
! kill -0 "$hung" 2>/dev/null || fail "the hung bench (pid $hung) is still running"

# 5. SIGINT after the first runs: the finished ones are reported, --resume flies the rest
"$BIN/lunar-bench" campaign "$CAMPAIGN" --out "$WORK/int" --jobs 1 --domain-base "$base" \
  > "$WORK/int.out" 2> "$WORK/int.err" &
camp=$!
trap 'kill -INT "$camp" 2>/dev/null || true' EXIT
for _ in $(seq 1200); do
  [ "$(ls "$WORK"/int/runs/*/result.json 2>/dev/null | wc -l)" -ge 2 ] && break
  kill -0 "$camp" 2>/dev/null || break
  sleep 0.1
done
kill -INT "$camp"
rc=0
wait "$camp" || rc=$?
trap - EXIT
[ "$rc" = 130 ] || { cat "$WORK/int.err"; fail "an interrupted campaign exited $rc (130 expected)"; }
done_n=$(/usr/bin/python3 -c "import junitparser,sys; print(list(junitparser.JUnitXml.fromfile(sys.argv[1]))[0].tests)" \
  "$WORK/int/junit.xml")
[ "$done_n" -ge 2 ] && [ "$done_n" -lt 10 ] || fail "the interrupted campaign's junit.xml has $done_n runs"
"$BIN/lunar-bench" campaign "$CAMPAIGN" --out "$WORK/int" --jobs 2 --domain-base "$base" --resume \
  > "$WORK/int2.out" 2> "$WORK/int2.err" || fail "--resume after SIGINT exited $?: $(tail -3 "$WORK/int2.err")"
grep -q "10 runs ($done_n done before, $((10 - done_n)) to fly)" "$WORK/int2.err" ||
  fail "--resume after SIGINT: $(head -1 "$WORK/int2.err")"
grep -q "^campaign smoke: 10 of 10 runs, 10 passed" "$WORK/int2.out" || fail "after --resume: $(cat "$WORK/int2.out")"

# --inprocess, then two of its runs flown again on the multi-process bench: the same touchdowns
rc=0
"$BIN/lunar-bench" campaign "$CAMPAIGN" --out "$WORK/inproc" --inprocess --refly 2 --jobs 2 --domain-base "$base" \
  > "$WORK/inproc.out" 2> "$WORK/inproc.err" || rc=$?
cat "$WORK/inproc.out"
[ "$rc" = 0 ] || { cat "$WORK/inproc.err"; fail "the in-process campaign exited $rc"; }
grep -q "multi-process re-flights: 2, 2 with the same touchdown" "$WORK/inproc.out" || fail "in-process re-flights"
/usr/bin/python3 - "$WORK/inproc" "$WORK/smoke" <<'PY' || fail "in-process campaign"
import json, sys, junitparser
inproc, multi = sys.argv[1], sys.argv[2]
suites = {s.name: s for s in junitparser.JUnitXml.fromfile(f"{inproc}/junit.xml")}
assert set(suites) == {"smoke", "smoke.multiprocess"}, set(suites)
assert suites["smoke"].tests == 10 and suites["smoke"].failures == 0, suites["smoke"].tests
assert suites["smoke.multiprocess"].tests == 2 and suites["smoke.multiprocess"].failures == 0
st = json.load(open(f"{inproc}/campaign.json"))
assert st["mode"] == "inprocess" and len(st["refly"]) == 2, st
for r in st["refly"]:
    a = json.load(open(f"{inproc}/runs/{r['run']}/run.json"))
    b = json.load(open(f"{inproc}/runs/{r['run']}/multiprocess/run.json"))
    c = json.load(open(f"{multi}/runs/{r['run']}/run.json"))  # the lockstep campaign's own run
    assert a["mode"] == "inprocess" and b["mode"] == "lockstep", (a["mode"], b["mode"])
    assert a["touchdown"] == b["touchdown"] == c["touchdown"], (r, a["touchdown"], b["touchdown"], c["touchdown"])
print(f"in-process: 10 runs, re-flown {[r['run'] for r in st['refly']]}: the same touchdowns")
PY

# 6. bad input
printf 'name: bad\nbase: %s\ndispersions:\n  - {field: vehicle.isp_s, dist: gauss, sigma: 1}\n' \
  "$SRC/deploy/scenarios/terminal-gate.yaml" > "$WORK/bad.yaml"
rc=0
"$BIN/lunar-bench" campaign "$WORK/bad.yaml" --out "$WORK/bad" > "$WORK/bad.out" 2>&1 || rc=$?
[ "$rc" = 2 ] || fail "a bad campaign exited $rc"
[ "$(wc -l < "$WORK/bad.out")" = 1 ] || fail "a bad campaign printed more than one line: $(cat "$WORK/bad.out")"
grep -q "bad.yaml: dispersions\[0\].dist = gauss: must be one of normal, truncated_normal, uniform" "$WORK/bad.out" ||
  fail "bad campaign message: $(cat "$WORK/bad.out")"
pass "campaign: $(head -1 "$WORK/campaign.out")"
