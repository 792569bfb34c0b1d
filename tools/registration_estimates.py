#!/usr/bin/python3
"""Do the registration estimates follow the pushed object?  Reads the
registration episodes of one or more `vmpc benchmark` folders (each episode's
steps.csv and task.toml) and bins every step by the object's true distance to
the goal: how far the goal registration's estimate is from the goal point,
how far the start registration's estimate has moved from the start point, and
the start estimate's weight lambda.  An estimate that follows the object has
its goal estimate as far from the goal as the object is.

    tools/registration_estimates.py out/bench [out/bench_seed1 ...] [--camera front]

Prints a markdown table (docs/experiments.md, 2026-12-17 day 8).
"""
import argparse
import csv
import glob
import math
import os
import statistics
import sys
import tomllib

BINS = ((0, 3), (3, 6), (6, 9), (9, 12), (12, 1e9))


def episode_rows(steps_path, camera):
    task_path = os.path.join(os.path.dirname(steps_path), "task.toml")
    try:
        with open(task_path, "rb") as f:
            task = tomllib.load(f)
        cam = task["camera"][camera]
        goal, start = cam["goal_points"][0], cam["start_points"][0]
    except (OSError, tomllib.TOMLDecodeError, KeyError, IndexError) as e:
        sys.exit(f"{task_path}: cannot read camera '{camera}''s goal and start points ({e})")
    need = [f"{camera}_start0_x", f"{camera}_start0_y", f"{camera}_start0_lambda", f"{camera}_goal0_x",
            f"{camera}_goal0_y", "true_px"]
    with open(steps_path, newline="") as f:
        reader = csv.DictReader(f)
        missing = [c for c in need if c not in (reader.fieldnames or [])]
        if missing:
            sys.exit(f"{steps_path}: missing columns {', '.join(missing)} (a registration episode of a simulated "
                     f"benchmark, camera '{camera}'?)")
        for r in reader:
            yield (float(r["true_px"]),
                   math.hypot(float(r[need[3]]) - goal[0], float(r[need[4]]) - goal[1]),
                   math.hypot(float(r[need[0]]) - start[0], float(r[need[1]]) - start[1]),
                   float(r[need[2]]))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("bench", nargs="+", help="vmpc benchmark output folders")
    ap.add_argument("--camera", default="front")
    a = ap.parse_args()
    files = []
    for b in a.bench:
        found = sorted(glob.glob(os.path.join(b, "episodes", "*", "registration*", "steps.csv")))
        if not found:
            sys.exit(f"{b}: no episodes/*/registration*/steps.csv (run `vmpc benchmark` with the registration cost)")
        files += found
    rows = [r for f in files for r in episode_rows(f, a.camera)]
    print(f"{len(files)} registration episodes, {len(rows)} steps\n")
    print("| true distance to the goal | steps | goal estimate's distance to the goal, median | goal estimate < 3 px "
          "from the goal | start estimate moved from d_0, median | lambda_start, median |")
    print("|---|---:|---:|---:|---:|---:|")
    for lo, hi in BINS:
        sel = [r for r in rows if lo <= r[0] < hi]
        if not sel:
            continue
        name = f"{lo}-{hi} px" if hi < 1e9 else f">= {lo} px"
        print(f"| {name} | {len(sel)} | {statistics.median(r[1] for r in sel):.1f} | "
              f"{100 * sum(r[1] < 3 for r in sel) / len(sel):.0f} % | {statistics.median(r[2] for r in sel):.1f} | "
              f"{statistics.median(r[3] for r in sel):.2f} |")


if __name__ == "__main__":
    main()
