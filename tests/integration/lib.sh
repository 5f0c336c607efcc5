# Helpers of the integration tests (sourced). Every process a test starts is stopped by PID.
set -euo pipefail
HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
fail() { echo "FAIL: $*" >&2; exit 1; }
pass() { echo "PASS: $*"; }
# json FILE EXPR: evaluates a Python expression on the JSON document j.
json() { python3 -c "import json,sys; j=json.load(open(sys.argv[1])); print($2)" "$1"; }
# A domain id of its own for each test run, so tests side by side never meet.
pick_domain() { echo $(( ($$ + ${1:-0}) % 150 + 20 )); }
# child_pid PARENT NAME: the pid of PARENT's child whose comm is NAME (polled for at most 30 s).
child_pid() {
  local parent=$1 name=$2 c i
  for i in $(seq 300); do
    for c in /proc/[0-9]*; do
      if [ "$(awk '{print $4}' "$c/stat" 2> /dev/null)" = "$parent" ] && [ "$(cat "$c/comm" 2> /dev/null)" = "$name" ]; then
        basename "$c"
        return 0
      fi
    done
    sleep 0.1
  done
  return 1
}
# Fails when any of the pids is still alive.
assert_all_gone() {
  for p in "$@"; do
    if kill -0 "$p" 2>/dev/null; then fail "process $p is still running"; fi
  done
}
pids_of() { json "$1" "' '.join(str(p['pid']) for p in j['processes'] if p['pid'])"; }
# orphan_shm BEFORE DOMAIN...: the Fast DDS shared-memory files new since BEFORE (an ls of
# /dev/shm) that no live process maps or holds open (left behind). A port's files (fastrtps_port*,
# sem.fastrtps_port*_mutex) count only for the ports of the DOMAINs the test ran on (7400 + 250 *
# domain and the 249 after it): a bench of another test opens its port mutexes only while it
# attaches, so they look unused while it runs.
orphan_shm() {
  # Without a domain every port file would be ignored: a check that could not fail.
  [ $# -gt 1 ] || { echo "orphan_shm: no DOMAIN given" >&2; return 2; }
  # Twice, 2 s apart: a DDS process of a test beside this one (a unit test's participant) that
  # is just leaving has closed its files but not yet removed them; what is left is what stays.
  local first
  first=$(orphan_shm_now "$@")
  [ -n "$first" ] || return 0
  sleep 2
  comm -12 <(echo "$first" | sort) <(orphan_shm_now "$@" | sort)
}
orphan_shm_now() {
  local before=$1 n port d ours
  shift
  for n in $(comm -13 <(echo "$before") <(ls /dev/shm | sort) | grep -E "fastrtps|fast_datasharing" || true); do
    port=$(echo "$n" | sed -nE 's/^(sem\.)?fastrtps_port([0-9]+)(_el|_mutex)?$/\2/p')
    if [ -n "$port" ]; then
      ours=0
      for d in "$@"; do
        if [ "$port" -ge $((7400 + 250 * d)) ] && [ "$port" -lt $((7650 + 250 * d)) ]; then ours=1; fi
      done
      [ "$ours" = 1 ] || continue
    fi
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
# wrapped_bench BIN DIR: DIR with the services of BIN (links) and DIR/lunar-bench, the wrapper
# script read from stdin (made executable): a test's own bench before the real one.
wrapped_bench() {
  mkdir -p "$2"
  for b in "$1"/lunar-*; do ln -sf "$b" "$2/"; done
  rm "$2/lunar-bench"
  cat > "$2/lunar-bench"
  chmod +x "$2/lunar-bench"
}
# make_host_pair NS_L NS_G VETH_L VETH_G: two "hosts", the network namespaces NS_L and NS_G
# joined by a veth pair made straight into them: 10.77.0.1/24 on NS_L's end, 10.77.0.2/24 on
# NS_G's (the addresses of lunar_hosts_participant, deploy/profiles/lunar.xml), lo up in each,
# IPv6 off (its neighbour discovery would be the veth's only other traffic).
make_host_pair() {
  local ns
  ip netns add "$1"
  ip netns add "$2"
  ip link add "$3" netns "$1" type veth peer name "$4" netns "$2"
  ip -n "$1" addr add 10.77.0.1/24 dev "$3"
  ip -n "$2" addr add 10.77.0.2/24 dev "$4"
  for ns in "$1" "$2"; do
    ip netns exec "$ns" sysctl -q -w net.ipv6.conf.all.disable_ipv6=1 net.ipv6.conf.default.disable_ipv6=1
    ip -n "$ns" link set lo up
  done
  ip -n "$1" link set "$3" up
  ip -n "$2" link set "$4" up
}
# del_host_pair NS...: kills what still runs in each namespace, by pid (a namespace lives while
# one does), then deletes it (with it its end of the veth, and so the pair).
del_host_pair() {
  local ns p
  for ns in "$@"; do
    for p in $(ip netns pids "$ns" 2> /dev/null); do kill -KILL "$p" 2> /dev/null || true; done
    ip netns del "$ns" 2> /dev/null || true
  done
}
# hosts_file_for NS_L OUT: deploy/hosts/netns-example.yaml with NS_L as the lander's namespace.
hosts_file_for() {
  sed -e "s/lunar-lander\\]/$1]/" "$HERE/../../deploy/hosts/netns-example.yaml" > "$2"
  grep -q "$1" "$2" || fail "the example's lander namespace was not replaced"
}
