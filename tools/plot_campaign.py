#!/usr/bin/python3
"""The training campaign's validation curves (README *Results*), from the
metrics.csv files of the shipped run folders, which every working day resumes
and appends to.

    tools/plot_campaign.py [--predictor models/sim_push/predictor]
                           [--registration models/sim_push/registration]
                           [-o docs/img/campaign_curves.png] [--day STEP ...]

Panels: the predictor's PSNR against copy-last; its obj_dist at predicted
steps 1, 2, 4, 8 and 15 as a ratio of stay-put (below 1: the model moves
pushed objects better than leaving them where they are; the line at 0.75 is
the target at step 8); the registration network's tracking error of pushed
objects at h = 8 against the zero flow.  --day marks the predictor step at
which a working day ended (vertical lines).  Uses Debian's matplotlib.
"""
import argparse
import collections
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import metrics_csv  # noqa: E402  (tools/metrics_csv.py)

HORIZONS = (1, 2, 4, 8, 13, 15)


def load(path):
    """(metric) -> [(step, value)] of the validation rows."""
    series = collections.defaultdict(dict)
    for step, split, metric, value in metrics_csv.rows(path, "plot_campaign"):
        if split == "val":
            series[metric][step] = value  # a resumed step overwrites
    return {k: sorted(v.items()) for k, v in series.items()}


def ratio(series, metric, baseline):
    base = dict(series.get(baseline, []))
    return [(s, v / base[s]) for s, v in series.get(metric, []) if base.get(s, 0) > 0]


def plot(ax, series, lines):
    """lines: (metric, style, label); metrics the series lacks are left out."""
    for metric, style, label in lines:
        pts = series.get(metric, [])
        if pts:
            ax.plot([s for s, _ in pts], [v for _, v in pts], style, ms=3, label=label)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--predictor", default="models/sim_push/predictor", help="predictor run folder")
    ap.add_argument("--registration", default="models/sim_push/registration", help="registration run folder")
    ap.add_argument("-o", "--out", default="docs/img/campaign_curves.png", help="output PNG")
    ap.add_argument("--day", type=int, action="append", default=[], help="predictor step at the end of a day")
    args = ap.parse_args()
    paths = {}
    for name in ("predictor", "registration"):
        path = os.path.join(getattr(args, name), "metrics.csv")
        if os.path.exists(path):
            paths[name] = path
    if "predictor" not in paths:
        sys.exit(f"plot_campaign: no metrics.csv in {args.predictor} (a predictor run folder)")
    pred = load(paths["predictor"])
    panels = 3 if "registration" in paths else 2
    fig, axes = plt.subplots(1, panels, figsize=(5.2 * panels, 3.8))

    ax = axes[0]
    plot(ax, pred, (("psnr", "-o", "predictor"), ("copy_last_psnr", "--", "copy last frame")))
    ax.set_title("validation PSNR (dB)")
    ax.set_xlabel("predictor step")
    ax.legend(fontsize=8)

    ax = axes[1]
    ratios = {f"step {h}": ratio(pred, f"obj_dist_t{h:02d}", f"stay_put_obj_dist_t{h:02d}") for h in HORIZONS}
    plot(ax, ratios, [(name, "-o", name) for name in ratios])
    ax.axhline(1.0, color="k", lw=0.8)
    ax.axhline(0.75, color="k", lw=0.8, ls=":", label="target at step 8")
    ax.set_title("pushed objects: obj_dist / stay-put")
    ax.set_xlabel("predictor step")
    ax.legend(fontsize=8)
    for day in args.day:
        for a in axes[:2]:
            a.axvline(day, color="0.7", lw=0.8)

    if "registration" in paths:
        reg = load(paths["registration"])
        ax = axes[2]
        plot(ax, reg, (("track_err_h08", "-o", "registration"), ("zero_flow_track_err_h08", "--", "zero flow")))
        ax.set_title("registration: tracking error at h = 8 (px)")
        ax.set_xlabel("registration step")
        ax.legend(fontsize=8)

    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
