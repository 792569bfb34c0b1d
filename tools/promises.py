#!/usr/bin/python3
"""What the planner is promised and what it gets.  Reads the episodes of one or
more simulated `vmpc benchmark` folders (each episode's steps.csv and
result.json) and compares, at every replan, the progress the chosen plan's
rollout predicts with the progress the object then made: one step ahead
(`expected_px - promised_next_px` against the true distance's drop over the
next real step) and over the horizon (`expected_px - promised_end_px` against
the drop over as many real steps), episodes split by success.

    tools/promises.py out/bench [out/bench2 ...] [--cost oracle] [--horizon 15]

A promise counts as kept when the object made at least half of it.  Prints a
markdown table (docs/experiments.md).
"""
import argparse
import csv
import glob
import json
import os
import statistics
import sys

NEED = ("step", "replanned", "expected_px", "promised_next_px", "promised_end_px", "true_px")


def episode(steps_path):
    """(success, rows, final): rows of (expected, promised next, promised end, true distance), one per step;
    final the true distance after the last step."""
    result_path = os.path.join(os.path.dirname(steps_path), "result.json")
    try:
        with open(result_path) as f:
            result = json.load(f)
        success, final = bool(result["success"]), float(result["final_px"][0])
    except (OSError, ValueError, KeyError, IndexError, TypeError) as e:
        sys.exit(f"{result_path}: cannot read the episode's success and final_px ({e})")
    rows = []
    with open(steps_path, newline="") as f:
        reader = csv.DictReader(f)
        missing = [c for c in NEED if c not in (reader.fieldnames or [])]
        if missing:
            sys.exit(f"{steps_path}: missing columns {', '.join(missing)} (a simulated benchmark's episode, written by a "
                     f"vmpc that records the plans' promises?)")
        for r in reader:
            if r["true_px"] == "":
                sys.exit(f"{steps_path}: step {r['step']} has no true_px (a simulated benchmark's episode?)")
            planned = r["replanned"] == "1" and r["expected_px"] != ""
            rows.append((float(r["expected_px"]) if planned else None,
                         float(r["promised_next_px"]) if planned else None,
                         float(r["promised_end_px"]) if planned else None, float(r["true_px"])))
    return success, rows, final


def summarise(episodes, horizon):
    """One table row's numbers over (rows, final) pairs."""
    next_p, next_r, end_p, end_r = [], [], [], []
    for rows, final in episodes:
        true = [r[3] for r in rows] + [final]
        for t, (expected, pn, pe, _) in enumerate(rows):
            if expected is None:
                continue
            next_p.append(expected - pn)
            next_r.append(true[t] - true[t + 1])
            if t + horizon < len(true):
                end_p.append(expected - pe)
                end_r.append(true[t] - true[t + horizon])

    def kept(promised, realised, at_least):
        pairs = [(p, r) for p, r in zip(promised, realised) if p >= at_least]
        return (sum(r >= 0.5 * p for p, r in pairs) / len(pairs), len(pairs)) if pairs else (float("nan"), 0)

    mean = lambda v: statistics.fmean(v) if v else float("nan")
    return (len(next_p), mean(next_p), mean(next_r), kept(next_p, next_r, 0.3), mean(end_p), mean(end_r),
            kept(end_p, end_r, 2.0))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("bench", nargs="+", help="vmpc benchmark output folders (simulated)")
    ap.add_argument("--cost", default="oracle", help="the cost whose episodes to read (default oracle)")
    ap.add_argument("--horizon", type=int, default=15, help="predicted steps of a plan (default 15)")
    a = ap.parse_args()
    print(f"| run | episodes | replans | promised / made, next step (px) | kept (promise >= 0.3 px) "
          f"| promised / made, {a.horizon} steps (px) | kept (promise >= 2 px) |")
    print("|---|---|---:|---|---:|---|---:|")
    for b in a.bench:
        found = sorted(glob.glob(os.path.join(b, "episodes", "*", a.cost, "steps.csv")) +
                       glob.glob(os.path.join(b, "episodes", "*", a.cost + "_draw*", "steps.csv")))
        if not found:
            sys.exit(f"{b}: no episodes/*/{a.cost}[_drawN]/steps.csv (a `vmpc benchmark` folder with the {a.cost} cost?)")
        groups = {True: [], False: []}
        unfinished = [p for p in found if not os.path.exists(os.path.join(os.path.dirname(p), "result.json"))]
        if unfinished:
            print(f"{b}: {len(unfinished)} episode(s) without result.json (still running?) left out", file=sys.stderr)
        if len(unfinished) == len(found):
            sys.exit(f"{b}: no finished {a.cost} episode (none has its result.json)")
        for path in (p for p in found if p not in unfinished):
            success, rows, final = episode(path)
            groups[success].append((rows, final))
        for success in (True, False):
            if not groups[success]:
                continue
            n, p1, r1, (k1, n1), pe, re, (ke, ne) = summarise(groups[success], a.horizon)
            label = "solved" if success else "failed"
            print(f"| {b} | {len(groups[success])} {label} | {n} | {p1:.2f} / {r1:.2f} | {100 * k1:.0f} % of {n1} "
                  f"| {pe:.2f} / {re:.2f} | {100 * ke:.0f} % of {ne} |")


if __name__ == "__main__":
    main()
