#!/usr/bin/python3
"""Plot a benchmark's episodes.csv as the paper's curves: for each cost, the
fraction of tasks whose final distance to the goal is under each threshold.

    tools/plot_benchmark.py out/episodes.csv [-o out/curves.png] [--success-px PX]

The success line is at the run's deploy.success_px, read from the config.toml
beside episodes.csv (the benchmark's effective config) unless --success-px;
none without either.

One panel per unit: pixels at 48x64 in the first camera (with the success
threshold marked) and centimetres (simulation's true distance); one line per
cost, and the start distances as a dashed reference.  Uses Debian's matplotlib.
"""
import argparse
import collections
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

COLUMNS = ("task_set", "task", "cost", "start_px", "start_cm", "final_px", "final_cm", "success")


def load(path):
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        missing = [c for c in COLUMNS if c not in (reader.fieldnames or [])]
        if missing:
            sys.exit(f"{path}: missing columns {', '.join(missing)} (is it a vmpc benchmark episodes.csv?)")
        rows = list(reader)
    if not rows:
        sys.exit(f"{path}: no episodes yet")
    return rows


def success_px_of(config):
    """deploy.success_px of the run's effective config; None (no line) without one."""
    if not os.path.exists(config):
        return None
    try:
        import tomllib
        with open(config, "rb") as f:
            return float(tomllib.load(f)["deploy"]["success_px"])
    except (OSError, KeyError, ValueError, ImportError) as e:
        sys.exit(f"{config}: no deploy.success_px ({e}); pass --success-px")


def curve(values, thresholds):
    n = len(values)
    return [sum(v <= t for v in values) / n for t in thresholds]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("episodes")
    ap.add_argument("-o", "--out", help="PNG (default: curves.png next to the csv)")
    ap.add_argument("--success-px", type=float, help="the success line (default: deploy.success_px of config.toml "
                    "beside the csv)")
    args = ap.parse_args()
    rows = load(args.episodes)
    if args.success_px is None:
        args.success_px = success_px_of(os.path.join(os.path.dirname(os.path.abspath(args.episodes)), "config.toml"))
    out = args.out or os.path.join(os.path.dirname(os.path.abspath(args.episodes)), "curves.png")

    by_cost = collections.OrderedDict()
    starts = {}
    for r in rows:
        by_cost.setdefault(r["cost"], []).append(r)
        starts[(r["task_set"], r["task"])] = (float(r["start_px"]), float(r["start_cm"]))
    ntasks = len(starts)

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for ax, unit, col, top in ((axes[0], "px (48x64, first camera)", "final_px", 40.0),
                               (axes[1], "cm (true, simulation)", "final_cm", 40.0)):
        thresholds = [top * i / 200 for i in range(201)]
        for cost, rs in by_cost.items():
            vals = [float(r[col]) for r in rs]
            ax.plot(thresholds, curve(vals, thresholds), label=f"{cost} ({len(vals)} tasks)", linewidth=2)
        ref = [s[0] if col == "final_px" else s[1] for s in starts.values()]
        ax.plot(thresholds, curve(ref, thresholds), "k--", linewidth=1, label="start distance")
        if col == "final_px" and args.success_px is not None:
            ax.axvline(args.success_px, color="grey", linestyle=":", label=f"success ({args.success_px:g} px)")
        ax.set_xlabel(f"final distance to the goal, {unit}")
        ax.set_ylabel("fraction of tasks within")
        ax.set_ylim(0, 1.02)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="lower right")
    fig.suptitle(f"vmpc pushing benchmark: {ntasks} tasks ({os.path.basename(os.path.dirname(os.path.abspath(args.episodes)))})")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
