#!/usr/bin/env python3
"""Compares benchmark JSON (deploy/bench.sh's out/bench/) against the committed baseline.

usage: compare.py BASELINE.json RESULTS_DIR

The baseline lists tracked figures: the JSON file, the key, which way is better, the baseline
value and what it means. For each, prints baseline, current and the ratio current / baseline,
and flags a regression when the figure is worse than the baseline by more than the baseline's
tolerance (a fraction). Exits 1 on any regression or missing figure, 0 otherwise.
"""
import json
import os
import sys


def main(argv):
    if len(argv) != 3:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    with open(argv[1]) as f:
        base = json.load(f)
    tol = float(base["tolerance"])
    bad = 0
    print(f"{'figure':58} {'baseline':>11} {'current':>11} {'ratio':>7}  verdict")
    for fig in base["figures"]:
        name = f"{fig['file'][:-5]}.{fig['key']}"
        path = os.path.join(argv[2], fig["file"])
        try:
            with open(path) as f:
                cur = float(json.load(f)[fig["key"]])
        except (OSError, KeyError, ValueError) as e:
            print(f"{name:58} {fig['baseline']:11.4g} {'-':>11} {'-':>7}  MISSING ({e})")
            bad += 1
            continue
        ratio = cur / fig["baseline"]
        worse = ratio > 1 + tol if fig["better"] == "lower" else ratio < 1 / (1 + tol)
        verdict = "REGRESSION" if worse else "ok"
        bad += worse
        print(f"{name:58} {fig['baseline']:11.4g} {cur:11.4g} {ratio:7.3f}  {verdict} ({fig['better']} is better)")
    print(f"{bad} regression(s) beyond {tol:.0%} of the baseline" if bad else f"no regression beyond {tol:.0%}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
