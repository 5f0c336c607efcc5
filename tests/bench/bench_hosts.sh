#!/usr/bin/env bash
# Benchmark of a bench spread over two hosts (not in CI; root: ip netns): two network namespaces
# joined by a veth pair, as integration.hosts makes them (lander 10.77.0.1, ground 10.77.0.2).
# Interleaved, ROUNDS times:
#   - the raw Fast DDS ping-pong (bench_dds_pingpong: TruthState out, the answer back) on one
#     host's loopback (lunar_participant: shared memory) and across the pair
#     (lunar_hosts_participant, the pong in the lander's namespace), plain and --secure;
#   - SCENARIO in lockstep on the loopback and across the pair (plant and sensor emulator on the
#     lander), plain and --secure.
# Prints one JSON document: every run, and per case the median round trip or real-time factor.
#   tests/bench/bench_hosts.sh BIN_DIR [SCENARIO] [ROUNDS] [WORK]
#   (BIN_DIR: the release build's bin, with bench_dds_pingpong and the services)
set -euo pipefail
source "$(dirname "$0")/../integration/lib.sh"  # make_host_pair, del_host_pair, hosts_file_for
[ $# -ge 1 ] || { echo "usage: tests/bench/bench_hosts.sh BIN_DIR [SCENARIO] [ROUNDS] [WORK]" >&2; exit 2; }
BIN=$(cd "$1" && pwd)
SRC=$(cd "$(dirname "$0")/../.." && pwd)
SC=${2:-$SRC/deploy/scenarios/nominal.yaml}
ROUNDS=${3:-3}
WORK=${4:-/tmp/lunar-bench-hosts}
[ "$(id -u)" = 0 ] || { echo "bench_hosts.sh: needs root (ip netns)" >&2; exit 2; }
[ -x "$BIN/bench_dds_pingpong" ] || { echo "bench_hosts.sh: no $BIN/bench_dds_pingpong (release preset)" >&2; exit 2; }
rm -rf "$WORK" && mkdir -p "$WORK"
NS_L="lunar-lander-b$$"
NS_G="lunar-ground-b$$"
# Domains outside the integration tests' (20-169) and the campaigns' (120 and up, by default).
D_RUN=230
D_PP=231
trap 'del_host_pair "$NS_L" "$NS_G"' EXIT
trap 'exit 130' INT TERM
make_host_pair "$NS_L" "$NS_G" "lnr-bl$$" "lnr-bg$$"
hosts_file_for "$NS_L" "$WORK/hosts.yaml"
"$SRC/deploy/security/make-security.sh" "$WORK/security" > /dev/null

# pingpong CASE [ARGS...]: one ping-pong, its JSON in WORK/CASE-ROUND.json
pingpong() {
  local name=$1
  shift
  timeout --foreground 300 "$@" --count 20000 --warmup 500 > "$WORK/$name-$round.json"
}
# fly CASE PREFIX [ARGS...]: one lockstep run of SCENARIO (the bench started through PREFIX, a
# string of words, "" for none), its summary in WORK/CASE-ROUND.json
fly() {
  local name=$1 rc=0
  local -a prefix
  read -r -a prefix <<< "$2"
  shift 2
  timeout --foreground 900 "${prefix[@]}" "$BIN/lunar-bench" run "$SC" --lockstep --quiet --no-live --domain "$D_RUN" \
    --out "$WORK/$name-$round" --json "$WORK/$name-$round.json" "$@" > "$WORK/$name-$round.log" 2>&1 || rc=$?
  [ "$rc" -le 1 ] || { echo "bench_hosts.sh: $name round $round exited $rc" >&2; tail -5 "$WORK/$name-$round.log" >&2; exit 3; }
}
PP=$BIN/bench_dds_pingpong
HOSTS=(--participant-profile lunar_hosts_participant --pong-run ip netns exec "$NS_L")
for round in $(seq "$ROUNDS"); do
  pingpong pp-loopback "$PP" --domain "$D_PP"
  pingpong pp-loopback-secure "$PP" --domain "$D_PP" --secure "$WORK/security"
  pingpong pp-pair ip netns exec "$NS_G" "$PP" --domain "$D_PP" "${HOSTS[@]}"
  pingpong pp-pair-secure ip netns exec "$NS_G" "$PP" --domain "$D_PP" --secure "$WORK/security" "${HOSTS[@]}"
  fly run-loopback ""
  fly run-loopback-secure "" --secure --security-dir "$WORK/security"
  fly run-pair "ip netns exec $NS_G" --hosts "$WORK/hosts.yaml"
  fly run-pair-secure "ip netns exec $NS_G" --hosts "$WORK/hosts.yaml" --secure --security-dir "$WORK/security"
done

python3 - "$WORK" "$ROUNDS" "$SC" << 'PY'
import json, statistics, sys
work, rounds, sc = sys.argv[1], int(sys.argv[2]), sys.argv[3]
out = {"benchmark": "hosts", "scenario": sc, "rounds": rounds, "pingpong": {}, "lockstep": {}}
for case in ("loopback", "loopback-secure", "pair", "pair-secure"):
    pp = [json.load(open(f"{work}/pp-{case}-{r}.json")) for r in range(1, rounds + 1)]
    out["pingpong"][case] = {
        "rtt_median_us": [round(p["rtt_median_us"], 1) for p in pp],
        "rtt_p99_us": [round(p["rtt_p99_us"], 1) for p in pp],
        "median_of_medians_us": round(statistics.median(p["rtt_median_us"] for p in pp), 1),
        "participant_profile": pp[0]["participant_profile"], "secure": pp[0]["secure"]}
    runs = [json.load(open(f"{work}/run-{case}-{r}.json")) for r in range(1, rounds + 1)]
    rtf = [r["real_time_factor"] for r in runs]
    out["lockstep"][case] = {
        "real_time_factor": [round(x, 2) for x in rtf],
        "median_real_time_factor": round(statistics.median(rtf), 2),
        "us_per_bus_step": round(statistics.median(r["run_wall_time_s"] / r["steps"] * 1e6 for r in runs), 1),
        "digests": sorted({r["digest"] for r in runs}), "verdicts": sorted({r["verdict"] for r in runs})}
print(json.dumps(out, indent=2))
PY
