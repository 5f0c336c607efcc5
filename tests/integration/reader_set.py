#!/usr/bin/env python3
"""The flight computer's DDS reader set, from what a passive probe saw of a bench run.

GIVEN the endpoints lunar-dds-probe recorded during a run (DISCOVERY, JSON lines) and the run's
summary (RUN, its processes and PIDs) THEN the process PROCESS (guidance, or can-bridge standing in
for it):
  - is one participant, announcing its own name;
  - (a) positive control: its discovery data is complete: its sensor readers are there;
  - (b) has no reader whose topic or type is TruthState;
  - (b') has exactly the readers of a flight computer (its sensors, the bench's commands, the
    ground's handover state), each once, so that no truth-carrying topic can slip in;
  - (c) positive control: the probe does see TruthState readers (of imu or monitor), so it would
    have seen one of PROCESS.
Participants are tied to processes by PID: Fast DDS puts the low 16 bits of the process id in
bytes 4-5 of a participant's GUID prefix, and the summary lists every service's PID.
Prints PASS/FAIL lines; exit 1 on any failure. usage: reader_set.py DISCOVERY RUN PROCESS
"""
import json
import sys

FLIGHT_COMPUTER_READERS = sorted(
    [f"lunar/{t}", f"lunar::msg::{t}"]
    for t in ("AltimeterSample", "BenchControl", "HandoverState", "ImuSample", "VelocimeterSample"))
SENSORS = ("ImuSample", "AltimeterSample", "VelocimeterSample")
failures = 0


def check(name, ok, detail=""):
    global failures
    print(("PASS: " if ok else "FAIL: ") + name + (": " + detail if detail else ""))
    failures += 0 if ok else 1
    return ok


def main():
    if len(sys.argv) != 4:
        print("usage: reader_set.py DISCOVERY RUN PROCESS", file=sys.stderr)
        return 2
    discovery, run, process = sys.argv[1:]
    endpoints = [json.loads(line) for line in open(discovery) if line.strip()]
    procs = [p for p in json.load(open(run))["processes"] if p["pid"]]
    by_pid16 = {}
    for p in procs:
        by_pid16.setdefault(p["pid"] & 0xFFFF, []).append(p["name"])
    clash = {k: v for k, v in by_pid16.items() if len(v) > 1}
    if not check("services have distinct low 16 bits of their PIDs", not clash, str(clash)):
        return 1
    groups = {}
    for e in endpoints:
        names = by_pid16.get(e["pid16"], ["(not a service)"]) if e["pid16"] is not None else ["(other vendor)"]
        g = groups.setdefault(names[0], {"prefixes": [], "names": [], "readers": [], "writers": []})
        if e["guid_prefix"] not in g["prefixes"]:
            g["prefixes"].append(e["guid_prefix"])
        if e["participant"] not in g["names"]:
            g["names"].append(e["participant"])
        g[e["kind"] + "s"].append([e["topic"], e["type"]])
    for k, v in sorted(groups.items()):
        print(f"  {k}: participants {v['prefixes']} named {v['names']}, {len(v['readers'])} readers, "
              f"{len(v['writers'])} writers")
    pid = [p["pid"] for p in procs if p["name"] == process]
    if not check(f"endpoints of the {process} process (pid {pid}) discovered", process in groups):
        return 1
    g = groups[process]
    named = sorted({e["guid_prefix"] for e in endpoints if e["participant"] == process})
    check(f"{process} is one participant announcing its name",
          len(g["prefixes"]) == 1 and g["names"] == [process] and all(p in g["prefixes"] for p in named),
          f"participants {g['prefixes']}, names {g['names']}, participants named {process}: {named}")
    missing = [t for t in SENSORS if [f"lunar/{t}", f"lunar::msg::{t}"] not in g["readers"]]
    check(f"(a) {process} reads its sensors (its discovery data is complete)", not missing,
          f"missing {missing}; {len(g['readers'])} readers in all")
    truth = [r for r in g["readers"] if "truthstate" in (r[0] + " " + r[1]).lower()]
    check(f"(b) {process} has no reader whose topic or type is TruthState", not truth,
          str(truth) if truth else str(sorted(r[0] for r in g["readers"])))
    check(f"(b') {process}'s readers are exactly its sensors, commands and handover", sorted(g["readers"]) ==
          FLIGHT_COMPUTER_READERS, str(sorted(g["readers"])))
    seen = [p for p in ("imu", "monitor") if ["lunar/TruthState", "lunar::msg::TruthState"] in
            groups.get(p, {}).get("readers", [])]
    check("(c) positive control: the probe sees TruthState readers", bool(seen), "of " + " ".join(seen))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
