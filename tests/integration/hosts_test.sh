#!/usr/bin/env bash
# A bench spread over two hosts (lunar-bench run --hosts, deploy/hosts/netns-example.yaml): two
# network namespaces this test makes, the lander's (plant, sensor emulator) and the ground's
# (flight computer, monitor, the bench itself), joined by a veth pair with addresses only inside
# them (10.77.0.1, 10.77.0.2: lunar_hosts_participant's in deploy/profiles/lunar.xml).
# GIVEN the short scenario WHEN it is flown across the pair, plain and --secure THEN
# - each service ran in the namespace the hosts file names (its network namespace read from /proc);
# - both runs end as the same scenario does on one host's loopback, with the same digest of every
#   sample (nothing lost or reordered across the wire), no process left;
# - the RTPS traffic crossed the veth both ways, unicast only, between the two addresses only
#   (the namespaces have no other interface than lo and the veth: nothing can leave them), and
#   the lockstep's critical path with it: every command and every IMU sample of the plain run;
# - the bench's type names, topic names and sample contents are on the wire in the clear in the
#   plain run and nowhere in the secure one (endpoint discovery and data encrypted).
# It prints the real-time factor of the three runs and the veth's own UDP round trip.
source "$(dirname "$0")/lib.sh"
BIN=$1
WORK=$2
SRC=$3
rm -rf "$WORK" && mkdir -p "$WORK"
[ "$(id -u)" = 0 ] || { echo "SKIP: needs root for ip netns and tcpdump"; exit 77; }
command -v tcpdump > /dev/null || fail "tcpdump missing (deploy/setup.sh installs it)"
SC=$HERE/scenarios/short.yaml
domain=$(pick_domain 17)
NS_L="lunar-lander-$$"
NS_G="lunar-ground-$$"
VETH_L="lnr-l$$"
VETH_G="lnr-g$$"
ADDR_L=10.77.0.1  # make_host_pair's addresses
ADDR_G=10.77.0.2
bench=
capture=
echo_pid=
cleanup() {
  local p _
  [ -n "$echo_pid" ] && kill "$echo_pid" 2> /dev/null || true
  if [ -n "$bench" ] && kill -INT "$bench" 2> /dev/null; then
    # the bench stops its services (up to 20 s each way, by pid); then what is left is killed
    for _ in $(seq 600); do kill -0 "$bench" 2> /dev/null || break; sleep 0.1; done
    kill -KILL "$bench" 2> /dev/null || true
  fi
  [ -n "$capture" ] && kill "$capture" 2> /dev/null || true
  del_host_pair "$NS_L" "$NS_G"
}
trap cleanup EXIT

# The two hosts: a veth pair made straight into the two namespaces, lo up in each, IPv4 only.
make_host_pair "$NS_L" "$NS_G" "$VETH_L" "$VETH_G"
for ns in "$NS_L" "$NS_G"; do
  ifaces=$(ip -n "$ns" -o link show | awk -F': ' '{print $2}' | sed 's/@.*//' | sort | tr '\n' ' ')
  want=$(printf '%s\n' lo "$([ "$ns" = "$NS_L" ] && echo "$VETH_L" || echo "$VETH_G")" | sort | tr '\n' ' ')
  [ "$ifaces" = "$want" ] || fail "$ns has interfaces '$ifaces', expected '$want' only"
done
# The wire's own round trip: a UDP echo on the lander, 500 round trips from the ground (median).
ip netns exec "$NS_L" python3 -c '
import socket
s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
s.bind(("'$ADDR_L'", 7399))
s.settimeout(30)
while True:
    d, a = s.recvfrom(2048)
    s.sendto(d, a)
' &
echo_pid=$!
rtt=$(ip netns exec "$NS_G" python3 -c '
import socket, statistics, time
s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
s.settimeout(1)
t = []
for i in range(520):
    b = time.perf_counter()
    try:
        s.sendto(bytes(262), ("'$ADDR_L'", 7399))
        s.recvfrom(2048)
    except OSError:
        time.sleep(0.05)
        continue
    if i >= 20:
        t.append(time.perf_counter() - b)
print(round(statistics.median(t) * 1e6) if len(t) >= 250 else "")
')
kill "$echo_pid"
wait "$echo_pid" 2> /dev/null || true
echo_pid=
[ -n "$rtt" ] || fail "no UDP echo across the veth pair"

# The shipped example with this run's namespace names.
hosts_file_for "$NS_L" "$WORK/hosts.yaml"

# netns_of PID: the name of the namespace PID's network namespace is.
netns_of() { ip netns identify "$1"; }

# fly NAME [BENCH ARGS...]: the bench in the ground namespace across the pair, the veth captured
# on the ground's side; checks where each service ran and how the run ended.
fly() {
  local name=$1 svc pid ns rc
  shift
  ip netns exec "$NS_G" tcpdump -i "$VETH_G" -n -U --immediate-mode -s 0 -w "$WORK/$name.pcap" 2> "$WORK/$name.tcpdump" &
  capture=$!
  for _ in $(seq 100); do grep -q "listening on" "$WORK/$name.tcpdump" 2> /dev/null && break; sleep 0.05; done
  grep -q "listening on" "$WORK/$name.tcpdump" || fail "$name: tcpdump did not start: $(cat "$WORK/$name.tcpdump")"
  # ip netns exec execs the bench: $! is the bench's own pid.
  ip netns exec "$NS_G" "$BIN/lunar-bench" run "$SC" --lockstep --quiet --no-live --domain "$domain" \
    --hosts "$WORK/hosts.yaml" --out "$WORK/$name" --json "$WORK/$name.json" "$@" > "$WORK/$name.log" 2>&1 &
  bench=$!
  # Each service's network namespace, read from /proc while it runs (the flight lasts seconds).
  local -A seen=()
  for _ in $(seq 600); do
    for svc in plant imu guidance monitor; do
      [ -n "${seen[$svc]:-}" ] && continue
      pid=$(pgrep -P "$bench" -x "lunar-$svc" || true)
      ns=
      [ -n "$pid" ] && ns=$(netns_of "$pid" 2> /dev/null || true)
      if [ -n "$ns" ]; then seen[$svc]=$ns; fi
    done
    [ ${#seen[@]} = 4 ] && break
    kill -0 "$bench" 2> /dev/null || break
    sleep 0.02
  done
  for svc in plant imu guidance monitor; do
    ns=${seen[$svc]:-}
    [ -n "$ns" ] || fail "$name: lunar-$svc was never seen running: $(cat "$WORK/$name.log")"
    case $svc in
      plant | imu) [ "$ns" = "$NS_L" ] || fail "$name: lunar-$svc ran in '$ns', not the lander's $NS_L" ;;
      *) [ "$ns" = "$NS_G" ] || fail "$name: lunar-$svc ran in '$ns', not the ground's $NS_G" ;;
    esac
  done
  rc=0
  for _ in $(seq 1200); do kill -0 "$bench" 2> /dev/null || break; sleep 0.1; done
  kill -0 "$bench" 2> /dev/null && fail "$name: the bench still runs after 120 s"
  wait "$bench" || rc=$?
  bench=
  sleep 0.3
  kill -INT "$capture"
  wait "$capture" || true
  capture=
  cat "$WORK/$name.log"
  [ "$rc" = 1 ] || fail "$name: exit code $rc, expected 1 (completed, no touchdown in 20 s)"
  [ "$(json "$WORK/$name.json" "j['verdict']")" = no_touchdown ] || fail "$name: verdict"
  [ "$(json "$WORK/$name.json" "j['steps']")" = 4000 ] || fail "$name: steps"
  [ "$(json "$WORK/$name.json" "sorted(p['name'] for p in j['processes'] if p['exit_code']==0)")" = \
    "['guidance', 'imu', 'monitor', 'plant']" ] || fail "$name: a service did not exit 0"
  [ "$(json "$WORK/$name/digest.json" "j['gaps']")" = 0 ] || fail "$name: sequence gaps"
  assert_all_gone $(pids_of "$WORK/$name.json")
}

# count NAME FILTER: packets of NAME's capture that match FILTER.
count() { tcpdump -n -r "$WORK/$1.pcap" "$2" 2> /dev/null | wc -l; }
RTPS='udp and udp[8:4] = 0x52545053'
# check_wire NAME: RTPS both ways, nothing but the two addresses' unicast.
check_wire() {
  local name=$1 l2g g2l other
  l2g=$(count "$name" "src host $ADDR_L and dst host $ADDR_G and $RTPS")
  g2l=$(count "$name" "src host $ADDR_G and dst host $ADDR_L and $RTPS")
  other=$(count "$name" "ip and not ((src host $ADDR_L and dst host $ADDR_G) or (src host $ADDR_G and dst host $ADDR_L))")
  echo "$name: $l2g RTPS packets lander -> ground, $g2l ground -> lander, $other other IPv4 packets"
  [ "$l2g" -gt 1000 ] || fail "$name: only $l2g RTPS packets from the lander crossed the veth"
  [ "$g2l" -gt 1000 ] || fail "$name: only $g2l RTPS packets from the ground crossed the veth"
  [ "$other" = 0 ] || fail "$name: $other IPv4 packets to or from another address (multicast, a stray peer)"
  [ "$(count "$name" ip6)" = 0 ] || fail "$name: IPv6 packets on the veth"
}
# clear_text NAME: what of the bench's data the capture shows in the clear, as three counts of
# packets: with a type name (endpoint discovery), with the vehicle's name "lander" (the key of every
# TruthState sample: user data), with a topic name outside a permissions document (endpoint
# discovery; the authentication handshake carries the signed permissions, topic names and all, in
# the clear, as DDS Security has it).
clear_text() {
  local text
  text=$(tcpdump -n -r "$WORK/$1.pcap" -A 2> /dev/null)
  echo "$(grep -c 'lunar::msg::' <<< "$text" || true) $(grep -c 'lander' <<< "$text" || true)" \
    "$(grep -o '.......lunar/ThrustCommand' <<< "$text" | grep -vc '<topic>' || true)"
}

# The same scenario on one host's loopback: the reference digest.
rc=0
timeout 300 "$BIN/lunar-bench" run "$SC" --lockstep --quiet --no-live --domain "$domain" --out "$WORK/loopback" \
  --json "$WORK/loopback.json" > "$WORK/loopback.log" 2>&1 || rc=$?
[ "$rc" = 1 ] || { cat "$WORK/loopback.log"; fail "loopback: exit code $rc, expected 1"; }
ref=$(json "$WORK/loopback.json" "j['digest']")
[ -n "$ref" ] && [ "$ref" != None ] || fail "loopback: no digest"

fly plain
check_wire plain
# The lockstep's critical path crossed the wire: every command of the flight computer went from
# the ground to the plant on the lander (its samples carry the source "guidance"; the plant reads
# nothing else of guidance's), and every IMU sample from the lander to the ground.
cmds=$(json "$WORK/plain/digest.json" "j['streams']['lunar/ThrustCommand/guidance']['samples']")
imus=$(json "$WORK/plain/digest.json" "j['streams']['lunar/ImuSample/imu']['samples']")
g2l_cmds=$(tcpdump -n -r "$WORK/plain.pcap" -A "src host $ADDR_G and dst host $ADDR_L" 2> /dev/null | grep -c guidance || true)
l2g_imus=$(tcpdump -n -r "$WORK/plain.pcap" -A "src host $ADDR_L and dst host $ADDR_G" 2> /dev/null | grep -c imu || true)
echo "plain: $g2l_cmds packets from guidance to the lander for $cmds commands, $l2g_imus with IMU samples for $imus"
[ "$cmds" -gt 900 ] && [ "$g2l_cmds" -ge "$cmds" ] ||
  fail "plain: $g2l_cmds packets of the flight computer's crossed to the lander for its $cmds commands"
[ "$l2g_imus" -ge "$imus" ] || fail "plain: $l2g_imus packets with IMU samples crossed for $imus samples"
[ "$(json "$WORK/plain.json" "j['digest']")" = "$ref" ] || fail "plain: digest $(json "$WORK/plain.json" "j['digest']") across the pair, $ref on loopback"
read -r types vehicle topics <<< "$(clear_text plain)"
echo "plain in the clear: $types packets with a type name, $vehicle with the vehicle's, $topics with a topic's"
[ "$types" -gt 0 ] && [ "$vehicle" -gt 1000 ] && [ "$topics" -gt 0 ] ||
  fail "plain: the bench's names are not on the wire in the clear (the secure check would prove nothing)"
plain_clear="$types/$vehicle/$topics"

fly secure --secure
check_wire secure
[ "$(json "$WORK/secure.json" "j['digest']")" = "$ref" ] || fail "secure: digest $(json "$WORK/secure.json" "j['digest']") across the pair, $ref on loopback"
read -r types vehicle topics <<< "$(clear_text secure)"
echo "secure in the clear: $types packets with a type name, $vehicle with the vehicle's, $topics with a topic's"
[ "$types $vehicle $topics" = "0 0 0" ] || fail "secure: the bench's discovery or data in the clear"

for name in loopback plain secure; do
  echo "$name: real-time factor $(json "$WORK/$name.json" "round(j['real_time_factor'], 1)")," \
    "$(json "$WORK/$name.json" "round(j['run_wall_time_s'] / j['steps'] * 1e6)") us per bus step"
done
echo "veth round trip (UDP echo of 262 bytes, median of 500): $rtt us"
pass "across two network namespaces: the loopback digest $ref plain and --secure; names in the clear $plain_clear packets plain, none secure"
