#!/usr/bin/python3
"""A second third-party side of the DBC agreement test (dbc_agreement_test.sh): Debian's canmatrix
(python3-canmatrix), which reads CAN FD DBC files (candied reads single-digit DLCs only, so it
cannot read lunar_hil_fd.dbc):
  (a) parses a DBC and writes what it read as JSON, in dbc_check.cjs's format, for can_dbc_tool check;
  (b) decodes every frame the C++ codec encoded (can_dbc_tool frames) with canmatrix's own frame
      decoder and compares each signal's physical value with the codec's (of a multiplexed
      message, the signals the multiplexer's value selects).
usage: dbc_check_canmatrix.py DBC FRAMES_JSON OUT_DBC_JSON
"""
import json
import sys

import canmatrix.formats


def number(v):
    return float(v) if v is not None else None


def main() -> int:
    if len(sys.argv) != 4:
        print("usage: dbc_check_canmatrix.py DBC FRAMES_JSON OUT_DBC_JSON", file=sys.stderr)
        return 2
    dbc_path, frames_path, out_path = sys.argv[1:]
    db = canmatrix.formats.loadp_flat(dbc_path)
    parser = "canmatrix (Debian python3-canmatrix)"
    messages = []
    signal_count = 0
    for fr in db.frames:
        signals = []
        for s in fr.signals:
            mux = "M" if s.multiplex == "Multiplexor" else (f"m{s.mux_val}" if s.mux_val is not None else "")
            signals.append({
                "name": s.name,
                "start_bit": s.start_bit,
                "length": s.size,
                "byte_order": "Intel" if s.is_little_endian else "Motorola",
                "signed": bool(s.is_signed),
                "scale": number(s.factor),
                "offset": number(s.offset),
                "min": number(s.min),
                "max": number(s.max),
                "unit": s.unit or "",
                "float32": bool(s.is_float) and s.size == 32,
                "mux": mux,
                "receivers": list(s.receivers),
                "comment": s.comment or "",
                "values": {str(k): v for k, v in s.values.items()} if s.values else None,
            })
            signal_count += 1
        attrs = fr.attributes
        messages.append({
            "id": fr.arbitration_id.id,
            "name": fr.name,
            "dlc": fr.size,
            "transmitter": fr.transmitters[0] if fr.transmitters else "",
            "cycle_ms": int(attrs.get("GenMsgCycleTime", 0)),
            "comment": fr.comment or "",
            "frame_format": attrs.get("VFrameFormat", "") if fr.is_fd else "",
            "brs": int(attrs.get("CANFD_BRS", -1)) if fr.is_fd else -1,
            "fd": bool(fr.is_fd),
            "signals": signals,
        })
    out = {
        "parser": parser,
        "baudrate": int(db.attributes.get("Baudrate", 0)),
        "baudrate_fd": int(db.attributes.get("BaudrateCANFD", 0)),
        "messages": messages,
    }
    with open(out_path, "w") as f:
        json.dump(out, f, indent=1)
    print(f"dbc_check_canmatrix: {parser} read {len(messages)} messages, {signal_count} signals from {dbc_path}")

    with open(frames_path) as f:
        frames = json.load(f)
    by_id = {fr.arbitration_id.id: fr for fr in db.frames}
    failures = 0
    compared = 0

    def fail(what):
        nonlocal failures
        if failures < 50:
            print("dbc_check_canmatrix: " + what, file=sys.stderr)
        failures += 1

    for rec in frames:
        fr = by_id.get(rec["id"])
        if fr is None:
            fail(f"frame {rec['name']} (id {rec['id']}) not in the DBC")
            continue
        if fr.name != rec["name"]:
            fail(f"id {rec['id']} is {fr.name} to the parser, {rec['name']} to the codec")
        data = bytearray.fromhex(rec["data"])
        if len(data) != fr.size:
            fail(f"{rec['name']} {rec['data']}: {len(data)} bytes, the DBC says {fr.size}")
            continue
        decoded = fr.decode(data)
        mux = next((s for s in fr.signals if s.multiplex == "Multiplexor"), None)
        mux_value = decoded[mux.name].raw_value if mux is not None else None
        carried = sorted(s.name for s in fr.signals if s.mux_val is None or s.mux_val == mux_value)
        if carried != sorted(rec["signals"]):
            fail(f"{rec['name']} {rec['data']}: the parser's signals {carried} are not the codec's {sorted(rec['signals'])}")
            continue
        for name in carried:
            sig = fr.signal_by_name(name)
            got = float(decoded[name].phys_value)
            want = rec["signals"][name]
            tol = 1e-6 * abs(float(sig.factor)) + 1e-12 * abs(want)
            if not abs(got - want) <= tol:
                fail(f"{rec['name']}.{name} of {rec['data']}: parser {got}, codec {want}")
            compared += 1
    print(f"dbc_check_canmatrix: decoded {len(frames)} frames of the codec, {compared} signal values compared: "
          f"{failures} differences")
    return 0 if failures == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
