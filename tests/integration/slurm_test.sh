#!/usr/bin/env bash
# lunar-bench campaign --engine slurm, on a real one-node Slurm cluster started here
# (deploy/slurm/local-cluster.sh: munge, slurmctld and slurmd of Debian's slurm-wlm, a generated
# configuration, loopback ports; stopped by pid at the end, nothing left running):
#   1. the smoke campaign flown as a job array gives the local engine's results: the same runs.csv
#      (but the wall times), junit.xml read by an independent parser, every task's end written by
#      the task on the node, and Slurm's own record of every task COMPLETED;
#   2. --resume submits only the runs not finished (an array of two);
#   3. a bench that crashes is an error with its reason; a task cancelled in Slurm (scancel of
#      one task while its bench runs) is an error naming Slurm's state; the campaign goes on;
#   4. SIGINT cancels the array and reports what finished (exit 130); --resume flies the rest;
#   5. a bad --engine or Slurm option: exit 2 and one line.
#   tests/integration/slurm_test.sh BIN_DIR WORK SOURCE_DIR
source "$(dirname "$0")/lib.sh"
BIN=$1
WORK=$2
SRC=$3
rm -rf "$WORK" && mkdir -p "$WORK"
CAMPAIGN=$SRC/deploy/campaigns/smoke.yaml
CLUSTER=$WORK/cluster
[ "$(id -u)" = 0 ] || fail "the one-node Slurm cluster runs as root (SlurmUser=root)"
base=$(( $(pick_domain 11) % 100 + 120 ))

stepds_before=$(pgrep -c -x slurmstepd || true)
cleanup() {
  "$SRC/deploy/slurm/local-cluster.sh" stop "$CLUSTER" > /dev/null 2>&1 || true
}
trap cleanup EXIT
"$SRC/deploy/slurm/local-cluster.sh" start "$CLUSTER" 2 4096 > "$WORK/cluster.out" ||
  fail "the one-node cluster did not start: $(cat "$WORK/cluster.out") $(tail -5 "$CLUSTER"/log/*.log)"
cat "$WORK/cluster.out"
export SLURM_CONF=$CLUSTER/slurm.conf
node=$(hostname -s)

# 1. the local engine, then the same campaign on Slurm
"$BIN/lunar-bench" campaign "$CAMPAIGN" --out "$WORK/local" --jobs 2 --domain-base "$base" --quiet \
  > "$WORK/local.out" 2>&1 || fail "the local smoke campaign exited $?: $(tail -5 "$WORK/local.out")"
rc=0
"$BIN/lunar-bench" campaign "$CAMPAIGN" --engine slurm --out "$WORK/slurm" --domain-base "$base" \
  --slurm-mem-mb 1536 > "$WORK/slurm.out" 2> "$WORK/slurm.err" || rc=$?
cat "$WORK/slurm.err" "$WORK/slurm.out"
[ "$rc" = 0 ] || fail "the smoke campaign on Slurm exited $rc"
grep -q "^campaign smoke: 10 of 10 runs, 10 passed, 0 failed, 0 errors" "$WORK/slurm.out" ||
  fail "the Slurm campaign did not report 10 passes"
job=$(cat "$WORK/slurm/slurm/job_id")
scontrol -o show job "$job" > "$WORK/scontrol.txt" || fail "scontrol does not know job $job"
/usr/bin/python3 - "$WORK/local" "$WORK/slurm" "$node" "$job" "$WORK/scontrol.txt" <<'PY' || fail "Slurm against local"
import csv, json, re, sys
import junitparser
local, slurm, node, job, scontrol = sys.argv[1:6]
def rows(d):
    return {r["run"]: {k: v for k, v in r.items() if k != "wall_time_s"} for r in csv.DictReader(open(f"{d}/runs.csv"))}
a, b = rows(local), rows(slurm)
assert len(a) == 10 and a.keys() == b.keys(), (a.keys(), b.keys())
for run in a:
    assert a[run] == b[run], (run, {k: (a[run][k], b[run][k]) for k in a[run] if a[run][k] != b[run][k]})
s = list(junitparser.JUnitXml.fromfile(f"{slurm}/junit.xml"))[0]
assert s.tests == 10 and s.failures == 0 and s.errors == 0, (s.tests, s.failures, s.errors)
st = json.load(open(f"{slurm}/campaign.json"))
assert st["engine"] == "slurm" and st["slurm_job"] == job and st["pass"] == 10, st
script = open(f"{slurm}/slurm/array.sh").read()
for line in ("#SBATCH --array=0-9\n", "#SBATCH --mem=1536M\n", "#SBATCH --cpus-per-task=1\n"):
    assert line in script, line
for i in range(10):
    end = dict(w.split("=", 1) for w in open(f"{slurm}/runs/{i:04d}/slurm-task.txt").read().split())
    assert end["exit"] == "0" and end["node"] == node and end["job"] == job and end["task"] == str(i), end
# Slurm's own record: every task of the array completed, exit 0
states = re.findall(r"ArrayTaskId=(\d+) .*?JobState=(\S+) .*?ExitCode=(\S+)", open(scontrol).read())
assert sorted(int(t) for t, _, _ in states) == list(range(10)), states
assert all(s == "COMPLETED" and e == "0:0" for _, s, e in states), states
print(f"Slurm job {job}: 10 tasks COMPLETED on {node}, runs.csv identical to the local engine's "
      f"(vertical speed p50 {st['vertical_speed_mps']['p50']:.4f} m/s), {st['runs_per_minute']:.1f} runs/min")
PY

# 2. --resume: only the runs without a result
rm "$WORK/slurm/runs/0002/result.json" "$WORK/slurm/runs/0007/result.json"
cp "$WORK/slurm/runs.csv" "$WORK/slurm-runs-before.csv"
"$BIN/lunar-bench" campaign "$CAMPAIGN" --engine slurm --out "$WORK/slurm" --domain-base "$base" --resume --quiet \
  > "$WORK/resume.out" 2> "$WORK/resume.err" || fail "--resume on Slurm exited $?: $(cat "$WORK/resume.err")"
grep -q "10 runs (8 done before, 2 to fly)" "$WORK/resume.err" || fail "--resume: $(cat "$WORK/resume.err")"
grep -q "^#SBATCH --array=0-1$" "$WORK/slurm/slurm/array.sh" || fail "--resume did not submit an array of two"
grep -q "^campaign smoke: 10 of 10 runs, 10 passed" "$WORK/resume.out" || fail "--resume: $(cat "$WORK/resume.out")"
/usr/bin/python3 - "$WORK/slurm-runs-before.csv" "$WORK/slurm/runs.csv" <<'PY' || fail "the resumed runs differ"
import csv, sys
a, b = ([{k: v for k, v in r.items() if k != "wall_time_s"} for r in csv.DictReader(open(p))] for p in sys.argv[1:3])
assert a == b, [(x, y) for x, y in zip(a, b) if x != y]
PY

# 3. a bench that crashes, and a task cancelled in Slurm while its bench runs
wrapped_bench "$BIN" "$WORK/failbin" <<EOF
#!/usr/bin/env bash
case "\$2" in
  */fail/runs/0000/scenario.yaml) echo "about to crash" >&2; kill -SEGV \$\$ ;;
  */fail/runs/0001/scenario.yaml) echo \$\$ > "$WORK/cancel.pid"; exec sleep 600 ;;
  */int/runs/*/scenario.yaml) sleep 2 ;;
esac
exec "$BIN/lunar-bench" "\$@"
EOF
sed -e 's/^runs: 5/runs: 1/' -e 's/^name: smoke/name: fail/' -e "s|^base: \.\./|base: $SRC/deploy/|" "$CAMPAIGN" \
  > "$WORK/fail.yaml"
rc=0
"$BIN/lunar-bench" campaign "$WORK/fail.yaml" --engine slurm --out "$WORK/fail" --domain-base "$base" \
  --bin-dir "$WORK/failbin" > "$WORK/fail.out" 2> "$WORK/fail.err" &
cpid=$!
for i in $(seq 300); do [ -s "$WORK/cancel.pid" ] && break; sleep 0.1; done
[ -s "$WORK/cancel.pid" ] || { kill -INT $cpid; fail "task 1 never started: $(cat "$WORK/fail.err")"; }
scancel "$(cat "$WORK/fail/slurm/job_id")_1" || fail "scancel of task 1"
wait $cpid || rc=$?
cat "$WORK/fail.out"
[ "$rc" = 1 ] || fail "a campaign with broken runs exited $rc (1 expected): $(cat "$WORK/fail.err")"
grep -q "^campaign fail: 2 of 2 runs, 0 passed, 0 failed, 2 errors" "$WORK/fail.out" || fail "fail campaign tally"
grep -q "^  run 0000 error: the bench died of signal 11 (Segmentation fault); its log ends: about to crash" \
  "$WORK/fail.out" || fail "the crashed run's reason"
grep -q "^  run 0001 error: Slurm task 1 (job [0-9]*_1) ended without its bench's end: CANCELLED" "$WORK/fail.out" ||
  fail "the cancelled task's reason"
kill -0 "$(cat "$WORK/cancel.pid")" 2> /dev/null && fail "the cancelled task's bench is still running"

# 4. SIGINT: the array cancelled, what finished reported; --resume flies the rest
sed -e 's/^name: smoke/name: int/' -e "s|^base: \.\./|base: $SRC/deploy/|" "$CAMPAIGN" > "$WORK/int.yaml"
"$BIN/lunar-bench" campaign "$WORK/int.yaml" --engine slurm --out "$WORK/int" --domain-base "$base" \
  --bin-dir "$WORK/failbin" > "$WORK/int.out" 2> "$WORK/int.err" &
cpid=$!
for i in $(seq 1200); do
  [ "$(find "$WORK/int/runs" -name result.json 2> /dev/null | wc -l)" -ge 2 ] && break
  sleep 0.1
done
kill -INT $cpid
rc=0
for i in $(seq 600); do kill -0 $cpid 2> /dev/null || break; sleep 0.1; done
kill -0 $cpid 2> /dev/null && { kill -KILL $cpid; fail "the campaign did not end 60 s after SIGINT"; }
wait $cpid || rc=$?
cat "$WORK/int.out"
[ "$rc" = 130 ] || fail "SIGINT: exit $rc (130 expected): $(tail -5 "$WORK/int.err")"
grep -q "cancelling Slurm job" "$WORK/int.err" || fail "SIGINT: no cancel: $(cat "$WORK/int.err")"
done_runs=$(find "$WORK/int/runs" -name result.json | wc -l)
[ "$done_runs" -ge 2 ] && [ "$done_runs" -lt 10 ] || fail "SIGINT: $done_runs runs reported"
for i in $(seq 100); do [ -z "$(squeue -h)" ] && break; sleep 0.1; done
[ -z "$(squeue -h)" ] || fail "the cancelled array is still queued: $(squeue -h)"
"$BIN/lunar-bench" campaign "$WORK/int.yaml" --engine slurm --out "$WORK/int" --domain-base "$base" --resume \
  --bin-dir "$WORK/failbin" --quiet > "$WORK/int2.out" 2> "$WORK/int2.err" ||
  fail "--resume after SIGINT exited $?: $(cat "$WORK/int2.err")"
grep -q "10 runs ($done_runs done before, $((10 - done_runs)) to fly)" "$WORK/int2.err" ||
  fail "--resume after SIGINT: $(cat "$WORK/int2.err")"
grep -q "^campaign int: 10 of 10 runs, 10 passed" "$WORK/int2.out" || fail "after --resume: $(cat "$WORK/int2.out")"

# 5. bad options
rc=0
"$BIN/lunar-bench" campaign "$CAMPAIGN" --engine pbs --out "$WORK/bad" > "$WORK/bad.out" 2>&1 || rc=$?
[ "$rc" = 2 ] && grep -q -- "--engine: pbs not in {local,slurm}" "$WORK/bad.out" ||
  fail "--engine pbs: exit $rc, $(cat "$WORK/bad.out")"
rc=0
"$BIN/lunar-bench" campaign "$CAMPAIGN" --engine slurm --slurm-cpus-per-task 0 --out "$WORK/bad" > "$WORK/bad.out" 2>&1 ||
  rc=$?
[ "$rc" = 2 ] && grep -q -- "--slurm-cpus-per-task: Value 0 not in range 1 to 1024" "$WORK/bad.out" ||
  fail "--slurm-cpus-per-task 0: exit $rc, $(cat "$WORK/bad.out")"

# the cluster stopped by its pids, nothing of it left
pids=$(cat "$CLUSTER/slurmctld.pid" "$CLUSTER/slurmd.pid" "$CLUSTER/munge/munged.pid")
trap - EXIT
"$SRC/deploy/slurm/local-cluster.sh" stop "$CLUSTER" || fail "the cluster did not stop"
for p in $pids; do
  kill -0 "$p" 2> /dev/null && fail "pid $p of the cluster is still running"
done
[ "$(pgrep -c -x slurmstepd || true)" = "$stepds_before" ] || fail "a slurmstepd is left running"
pass "campaigns on a one-node Slurm cluster: the local engine's results, --resume, errors, SIGINT"
