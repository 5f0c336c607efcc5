#!/usr/bin/env bash
# GIVEN captures on every non-loopback interface that is up WHEN the bench runs the short scenario
# THEN not one RTPS or DDS-multicast packet appears there, while
# - the same filter on lo sees the bench's own RTPS traffic (the filter matches real Fast DDS), and
# - the same capture method, inside two network namespaces this test makes and joins with a veth
#   pair, sees an RTPS packet sent on purpose across it (the capture works on a real interface).
source "$(dirname "$0")/lib.sh"
BIN=$1
WORK=$2
rm -rf "$WORK" && mkdir -p "$WORK"
[ "$(id -u)" = 0 ] || { echo "SKIP: needs root for tcpdump and ip netns"; exit 77; }
command -v tcpdump >/dev/null || fail "tcpdump missing (deploy/setup.sh installs it)"
FILTER='(udp and udp[8:4] = 0x52545053) or (dst net 239.255.0.0/16)'
CAPTURES=()
NS_A="lunar-iso-a-$$"
NS_B="lunar-iso-b-$$"
cleanup() {
  for p in "${CAPTURES[@]:-}"; do [ -n "$p" ] && kill "$p" 2>/dev/null || true; done
  ip netns del "$NS_A" 2>/dev/null || true
  ip netns del "$NS_B" 2>/dev/null || true
}
trap cleanup EXIT

# start_capture NAME [netns] IFACE: tcpdump in the background, waits until it listens.
start_capture() {
  local name=$1 ns=$2 ifc=$3
  local run=()
  [ -n "$ns" ] && run=(ip netns exec "$ns")
  "${run[@]}" tcpdump -i "$ifc" -n -U --immediate-mode -s 96 -c 2000 -w "$WORK/$name.pcap" "$FILTER" 2> "$WORK/$name.err" &
  CAPTURES+=($!)
  for _ in $(seq 100); do grep -q "listening on" "$WORK/$name.err" 2>/dev/null && return 0; sleep 0.05; done
  fail "tcpdump on $ifc did not start: $(cat "$WORK/$name.err")"
}
stop_captures() {
  sleep 0.5
  for p in "${CAPTURES[@]}"; do kill -INT "$p" 2>/dev/null || true; done
  for p in "${CAPTURES[@]}"; do wait "$p" 2>/dev/null || true; done
  CAPTURES=()
}
count() { tcpdump -n -r "$WORK/$1.pcap" 2>/dev/null | wc -l; }

# 1. Positive control in namespaces of our own: a veth pair between A and B.
ip netns add "$NS_A"
ip netns add "$NS_B"
ip link add "veth-a$$" netns "$NS_A" type veth peer name "veth-b$$" netns "$NS_B"
ip -n "$NS_A" addr add 10.213.77.1/24 dev "veth-a$$"
ip -n "$NS_B" addr add 10.213.77.2/24 dev "veth-b$$"
ip -n "$NS_A" link set "veth-a$$" up
ip -n "$NS_B" link set "veth-b$$" up
start_capture control "$NS_A" "veth-a$$"
# An RTPS 2.3 header (magic, version, vendor, GUID prefix), sent on purpose from B to A.
ip netns exec "$NS_B" bash -c 'for i in 1 2 3; do printf "RTPS\x02\x03\x01\x0fCONTROL-GUID" > /dev/udp/10.213.77.1/7400; sleep 0.1; done'
stop_captures
seen=$(count control)
[ "$seen" -ge 1 ] || fail "positive control: the capture saw nothing on veth-a ($seen packets)"
pass "positive control: $seen RTPS packets seen on a veth inside the test's own namespaces"

# 2. The bench, captured on every non-loopback interface that is up, and on lo.
ifaces=()
while read -r ifc state; do
  ifc=${ifc%@*}
  [ "$ifc" = lo ] && continue
  if [ "$state" = DOWN ]; then echo "interface $ifc is down: nothing can leave through it"; continue; fi
  ifaces+=("$ifc")
done < <(ip -o link show | awk -F': ' '{split($3, f, " "); s="UP"; if ($3 !~ /[<,]UP[,>]/) s="DOWN"; print $2, s}')
echo "capturing on: ${ifaces[*]:-(none up)} and lo"
for ifc in "${ifaces[@]}"; do start_capture "if-$ifc" "" "$ifc"; done
start_capture lo "" lo
rc=0
timeout 240 "$BIN/lunar-bench" run "$HERE/scenarios/short.yaml" --quiet --domain "$(pick_domain 7)" \
  --out "$WORK/run" --json "$WORK/run.json" > "$WORK/run.stdout" 2>&1 || rc=$?
[ "$rc" = 1 ] || { cat "$WORK/run.stdout"; fail "bench run: exit $rc"; }
stop_captures
assert_all_gone $(pids_of "$WORK/run.json")
lo_seen=$(count lo)
[ "$lo_seen" -ge 1 ] || fail "the filter saw no RTPS on lo: it would not see the bench's packets anywhere"
pass "the same filter sees the bench's RTPS traffic on lo ($lo_seen packets, capture capped at 2000)"
for ifc in "${ifaces[@]}"; do
  n=$(count "if-$ifc")
  if [ "$n" != 0 ]; then
    tcpdump -n -r "$WORK/if-$ifc.pcap" 2>/dev/null | head -5
    fail "$n bench packets left through $ifc"
  fi
  pass "no bench packet on $ifc"
done
