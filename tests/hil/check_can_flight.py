#!/usr/bin/env python3
"""Checks a bench run flown over CAN in the hil VM; prints one line per check and exits 1 when any fails.

  check_can_flight.py landing --ref REF.json --run RUN.json --out RUN_DIR --iface vcan0
      the touchdown against the DDS-only run of the same scenario (within the CAN quantisation
      bound), and a clean bus (tests/hil/can_flight_job.sh)
  check_can_flight.py faults --run RUN.json --out RUN_DIR --iface vcan0 --gateway GW.json --cangw RULES.txt
      the board's E2E counts against the faults the gateway and cangw injected
      (tests/hil/can_faults_job.sh)
"""
import argparse
import json
import re
import sys

# The CAN quantisation bound on a touchdown (hil/dbc/README.md; tests/hil/can_loop_test.cpp).
SPEED_BOUND_MPS = 0.05
MISS_BOUND_M = 5.0
PROPELLANT_BOUND_KG = 1.0
COUNTER_MODULO = 15  # the E2E counter runs 0..14: a gap of n frames shows as n mod 15 lost
MAX_DELTA = 3  # the receivers' largest counter step still taken as "some lost"

failures = 0


def check(name, ok, detail=""):
    global failures
    print(("PASS " if ok else "FAIL ") + name + (": " + detail if detail else ""))
    if not ok:
        failures += 1


def load(path):
    with open(path) as f:
        return json.load(f)


def e2e(stats, name, field):
    return stats.get("e2e", {}).get(name, {}).get(field, 0)


def common(a, run, bridge, board):
    check("the handover was accepted once", board.get("handovers_accepted") == 1, str(board.get("handovers_accepted")))
    check("both commands taken", board.get("commands") == 2 and board.get("commands_rejected") == 0,
          f"{board.get('commands')} taken, {board.get('commands_rejected')} rejected")
    check("no cycle held or incomplete at the bridge", bridge["cycles_held"] == 0 and bridge["cycles_incomplete"] == 0,
          f"held {bridge['cycles_held']}, incomplete {bridge['cycles_incomplete']}")
    check("every cycle sent was published", bridge["cycles_sent"] == bridge["cycles_published"] > 0,
          f"sent {bridge['cycles_sent']}, published {bridge['cycles_published']}")
    bad = sum(e2e(bridge, m, f) for m in bridge.get("e2e", {})
              for f in ("crc_error", "wrong_sequence", "repeated", "lost", "wrong_length"))
    check("the bridge saw no E2E error (nothing was injected toward it)", bad == 0, str(bad))
    check("no stale, late or undecodable frame at the bridge, nothing refused by the codec",
          bridge["stale_dropped"] == 0 and bridge["late_dropped"] == 0 and bridge["decode_errors"] == 0
          and bridge["encode_errors"] == 0,
          f"stale {bridge['stale_dropped']}, late {bridge['late_dropped']}, decode {bridge['decode_errors']}, "
          f"encode {bridge['encode_errors']}")
    log = f"{a.out}/candump-{a.iface}.log"
    with open(log) as f:
        lines = f.read().splitlines()
    check("the candump log holds every frame of both directions",
          len(lines) == bridge["frames_to_board"] + bridge["frames_received"] == bridge["candump_lines"],
          f"{len(lines)} lines, {bridge['frames_to_board']} sent + {bridge['frames_received']} received")
    # Classic: ID#16 hex digits; the FD variant: ID##1 (bit-rate switch) and 24 hex digits (12 bytes).
    frame = r"[0-9A-F]{3}##1[0-9A-F]{24}" if a.fd else r"[0-9A-F]{3}#[0-9A-F]{16}"
    pattern = re.compile(r"\(\d+\.\d{6}\) " + re.escape(a.iface) + " " + frame)
    odd = [l for l in lines if not pattern.fullmatch(l)]
    check("every line in candump log format, every frame " + ("a 12-byte FD frame with BRS" if a.fd else "8 bytes classic"),
          not odd, odd[0] if odd else lines[0] if lines else "empty")
    lat = [bridge[k] for k in ("dds_to_can_us", "can_to_dds_us", "board_response_us")]
    check("latencies measured", all(0 < x["p50"] <= x["p99"] for x in lat),
          f"DDS->CAN p50 {bridge['dds_to_can_us']['p50']:.0f} us p99 {bridge['dds_to_can_us']['p99']:.0f} us; "
          f"CAN->DDS p50 {bridge['can_to_dds_us']['p50']:.0f} us p99 {bridge['can_to_dds_us']['p99']:.0f} us; "
          f"board response p50 {bridge['board_response_us']['p50']:.0f} us p99 {bridge['board_response_us']['p99']:.0f} us")


def landing(a):
    ref, run = load(a.ref), load(a.run)
    bridge = load(a.out + "/can-bridge-stats.json")
    board = load(a.out + "/board-emu-stats.json")
    check("the DDS-only reference landed", ref.get("verdict") == "landed", ref.get("verdict", "?"))
    check("the run over CAN landed", run.get("verdict") == "landed", run.get("verdict", "?") + " " + run.get("message", ""))
    rt, ct = ref.get("touchdown") or {}, run.get("touchdown") or {}
    for key, bound in (("vertical_speed_mps", SPEED_BOUND_MPS), ("horizontal_speed_mps", SPEED_BOUND_MPS),
                       ("miss_distance_m", MISS_BOUND_M), ("propellant_left_kg", PROPELLANT_BOUND_KG)):
        if key in rt and key in ct:
            d = ct[key] - rt[key]
            check(f"touchdown {key} within {bound} of the DDS-only run", abs(d) <= bound,
                  f"CAN {ct[key]:.4f}, DDS {rt[key]:.4f}, difference {d:+.4f}")
        else:
            check(f"touchdown {key} in both summaries", False)
    want = "CAN FD" if a.fd else "classic CAN"
    check("the bridge and the board used the " + want + " message set",
          bridge.get("wire_format") == board.get("wire_format") == want,
          f"bridge {bridge.get('wire_format')}, board {board.get('wire_format')}")
    check("no safe mode", board.get("safe_mode_entries", -1) == 0, str(board.get("safe_mode_entries")))
    bad = sum(e2e(board, m, f) for m in board.get("e2e", {})
              for f in ("crc_error", "wrong_sequence", "repeated", "lost", "wrong_length"))
    check("the board saw no E2E error on the clean bus", bad == 0, str(bad))
    common(a, run, bridge, board)


def gateway_dropped(gw, direction, can_id):
    ids = gw[direction]["ids"]
    for k, v in ids.items():
        try:
            if int(k, 0) == can_id:
                return v.get("dropped", 0)
        except ValueError:
            pass
    return 0


def faults(a):
    run = load(a.run)
    bridge = load(a.out + "/can-bridge-stats.json")
    board = load(a.out + "/board-emu-stats.json")
    gw = load(a.gateway)
    check("the run ended at its time limit, no touchdown", run.get("verdict") == "no_touchdown",
          run.get("verdict", "?") + " " + run.get("message", ""))
    # The gaps the gateway made, and what a profile-11 receiver (counter 0..14, max delta 3) sees
    # of each: a counter step of (n mod 15) + 1; 2..3 is "some lost", more a wrong sequence.
    gaps = (2, 50)
    want_lost = sum(n % COUNTER_MODULO for n in gaps)
    want_some_lost = sum(1 for n in gaps if 1 < n % COUNTER_MODULO + 1 <= MAX_DELTA)
    want_wrong = sum(1 for n in gaps if n % COUNTER_MODULO + 1 > MAX_DELTA)
    for can_id, name in ((0x040, "ImuDeltaVelocity"), (0x041, "ImuDeltaAngle")):
        d = gateway_dropped(gw, "a2b", can_id)
        check(f"the gateway dropped {' + '.join(map(str, gaps))} {name} frames", d == sum(gaps), str(d))
        got = (e2e(board, name, "ok_some_lost"), e2e(board, name, "wrong_sequence"), e2e(board, name, "lost"))
        check(f"the board's E2E receiver on {name}: {want_some_lost} gap with some lost, {want_wrong} wrong sequence, "
              f"{want_lost} lost by the counter", got == (want_some_lost, want_wrong, want_lost),
              f"some lost {got[0]}, wrong sequence {got[1]}, lost {got[2]}")
    first = board.get("first_safe_mode_t_s", -1)
    check("the short loss (10 s) ridden through, the long one (14 s) in safe mode once",
          board.get("safe_mode_entries") == 1 and 14.0 <= first <= 16.5,
          f"{board.get('safe_mode_entries')} entries, the first at t = {first} s, IMU gaps {board.get('imu_gaps')}")
    text = open(a.cangw).read()
    m = re.search(r"-f 052:7FF[^\n]*?# (\d+) handled", text) or re.search(r"052[^\n]*?(\d+) handled", text)
    handled = int(m.group(1)) if m else -1
    crc = e2e(board, "VelocimeterZ", "crc_error")
    check("every VelocimeterZ frame cangw corrupted is a CRC error at the board, exactly",
          handled > 0 and crc == handled, f"cangw handled {handled}, board CRC errors {crc}")
    others = sum(e2e(board, n, "crc_error") for n in board.get("e2e", {}) if n != "VelocimeterZ")
    check("no other CRC error at the board", others == 0, str(others))
    common(a, run, bridge, board)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("mode", choices=("landing", "faults"))
    ap.add_argument("--ref")
    ap.add_argument("--run", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--iface", default="vcan0")
    ap.add_argument("--gateway")
    ap.add_argument("--cangw")
    ap.add_argument("--fd", action="store_true", help="the run used the CAN FD variant of the message set")
    a = ap.parse_args()
    landing(a) if a.mode == "landing" else faults(a)
    print(f"{failures} check(s) failed" if failures else "all checks passed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
