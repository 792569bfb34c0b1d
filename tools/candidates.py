#!/usr/bin/python3
"""The capacity candidates side by side (README *Models in the repository*),
read from their run folders' metrics.csv: training hours past the growth,
obj_dist as a ratio of stay-put at predicted steps 1/4/8/15 on the validation
windows and on the fixed sample of training windows, at the last evaluation,
and step 8's mean over the last three evaluations (one evaluation's spread is
about ±0.02), and the share of the validation objects at rest that the model
drags more than 2 px at step 8 (still_dragged_share_t08; – where a run's
evaluations predate it).

    tools/candidates.py [RUN ...] [--since 82585]

Without RUN: models/sim_push/predictor and every folder in
models/sim_push/candidates/.  --since: the step the candidates were grown at
(hours and evaluations count from there).  The figures are read, never typed.
"""
import argparse
import collections
import glob
import os
import sys

import metrics_csv  # tools/metrics_csv.py

STEPS = (1, 4, 8, 15)


def load(path):
    """(val: step -> metric -> value, train rows: [(step, steps_per_s)])"""
    val = collections.defaultdict(dict)
    rate = {}
    for step, split, metric, value in metrics_csv.rows(path, "candidates.py"):
        if split == "val":
            val[step][metric] = value
        elif metric == "steps_per_s":
            rate[step] = value  # a resumed step overwrites
    return val, sorted(rate.items())


def ratios(m, prefix=""):
    try:
        return [m[f"{prefix}obj_dist_t{t:02d}"] / m[f"{prefix}stay_put_obj_dist_t{t:02d}"] for t in STEPS]
    except (KeyError, ZeroDivisionError):
        return None


def hours(rate, since):
    """sum of (steps of each logging interval) / (its rate), for steps past `since`"""
    total, prev = 0.0, since
    for step, r in rate:
        if step <= since:
            continue
        if r > 0:
            total += (step - prev) / r
        prev = step
    return total / 3600


def dragged(m):
    v = m.get("still_dragged_share_t08")
    return f"{100 * v:.1f} %" if v is not None else "–"


def fmt(v):
    return "/".join(f"{x:.2f}" for x in v) if v else "–"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="*")
    ap.add_argument("--since", type=int, default=82585, help="the step the candidates were grown at")
    args = ap.parse_args()
    runs = args.runs or ["models/sim_push/predictor"] + sorted(glob.glob("models/sim_push/candidates/*/"))
    print("| run | steps past the growth | hours | val 1/4/8/15 (last) | step 8, last 3 | train 1/4/8/15 (last) "
          "| at rest, dragged > 2 px at 8 |")
    print("|---|---:|---:|---|---:|---|---:|")
    for run in runs:
        path = os.path.join(run, "metrics.csv")
        if not os.path.isfile(path):
            sys.exit(f"candidates.py: {path} does not exist; is {run} a predictor run folder?")
        val, rate = load(path)
        evals = [s for s in sorted(val) if ratios(val[s])]
        past = [s for s in evals if s >= args.since]
        if not past:
            print(f"| {run.rstrip('/')} | 0 | 0 | – | – | – | – |")
            continue
        last = past[-1]
        t8 = [ratios(val[s])[2] for s in past[-3:]]
        print(f"| {run.rstrip('/')} | {last - args.since:,} | {hours(rate, args.since):.1f} | {fmt(ratios(val[last]))} "
              f"| {sum(t8) / len(t8):.2f} | {fmt(ratios(val[last], 'train_'))} | {dragged(val[last])} |")


if __name__ == "__main__":
    main()
