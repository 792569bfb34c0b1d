#!/usr/bin/python3
"""Plot a training run's metrics.csv (step,split,metric,value) as PNG.

    tools/plot_metrics.py runs/pred/metrics.csv [-o runs/pred/metrics.png]

Panels: the training loss terms over steps; the validation metrics over steps
next to their baselines (copy_last_* and stay_put_* for the predictor,
zero_flow_* for the registration net); and, at the last evaluation, the
per-step curves (psnr_tNN, ssim_tNN, obj_dist_tNN, track_err_hNN) against the
baseline.  Uses Debian's matplotlib.
"""
import argparse
import collections
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import metrics_csv  # noqa: E402  (tools/metrics_csv.py)

BASELINES = ("copy_last_", "zero_flow_", "stay_put_")
COUNTS = ("moved_objects", "moving_pairs", "moving_visible_pairs", "moving_patch_pairs")  # how many were averaged, not plotted


def load(path):
    series = collections.defaultdict(list)  # (split, metric) -> [(step, value)]
    for step, split, metric, value in metrics_csv.rows(path, "plot_metrics.py"):
        series[(split, metric)].append((step, value))
    return series


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("metrics", help="metrics.csv of a run")
    ap.add_argument("-o", "--out", help="output PNG (default: metrics.png beside the CSV)")
    args = ap.parse_args()
    if not os.path.exists(args.metrics):
        sys.exit(f"plot_metrics: {args.metrics}: no such file")
    series = load(args.metrics)
    if not series:
        sys.exit(f"plot_metrics: {args.metrics}: no rows")
    out = args.out or os.path.join(os.path.dirname(args.metrics) or ".", "metrics.png")

    per_step = re.compile(r"^(.*)_(t|h)(\d+)$")
    train = sorted(m for (s, m) in series if s == "train" and m not in ("steps_per_s", "teacher_forcing"))
    val = sorted(m for (s, m) in series if s == "val" and not per_step.match(m) and not m.startswith(BASELINES))
    curves = sorted({per_step.match(m).group(1) for (s, m) in series
                     if s == "val" and per_step.match(m) and not m.startswith(BASELINES + COUNTS)})

    def indices(prefix):
        return sorted({int(per_step.match(m).group(3)) for (sp, m) in series
                       if sp == "val" and per_step.match(m) and per_step.match(m).group(1) == prefix})

    # a family with one index (photometric_h1) is a metric over steps; a
    # family without a mean (track_err_hNN) also gets every index over steps
    val += [m for c in curves if len(indices(c)) == 1
            for m in sorted(m for (sp, m) in series if sp == "val" and per_step.match(m)
                            and per_step.match(m).group(1) == c)]
    over_steps = [c for c in curves if len(indices(c)) > 1 and c not in val]
    curves = [c for c in curves if len(indices(c)) > 1]
    panels = 1 + len(val) + len(over_steps) + len(curves)
    cols = min(3, panels)
    rows = (panels + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(5 * cols, 3.6 * rows), squeeze=False)
    axes = [a for r in axes for a in r]
    ax = axes[0]
    for m in train:
        pts = series[("train", m)]
        ax.plot([p[0] for p in pts], [p[1] for p in pts], label=m)
    ax.set_yscale("symlog", linthresh=1e-3)
    ax.set_title("training")
    ax.set_xlabel("step")
    ax.legend(fontsize=7)
    i = 1
    for m in val:
        ax = axes[i]
        i += 1
        pts = series[("val", m)]
        ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-", label="model")
        for b in BASELINES:
            if ("val", b + m) in series:
                bp = series[("val", b + m)]
                ax.plot([p[0] for p in bp], [p[1] for p in bp], "--", label=b.rstrip("_").replace("_", "-"))
        ax.set_title(f"validation {m}")
        ax.set_xlabel("step")
        ax.legend(fontsize=7)
    for c in over_steps:
        ax = axes[i]
        i += 1
        for k, idx in enumerate(indices(c)):
            for prefix, style in [("", "o-"), *[(b, "--") for b in BASELINES]]:
                name = next((m for (sp, m) in series if sp == "val" and per_step.match(m)
                             and per_step.match(m).group(1) == prefix + c and int(per_step.match(m).group(3)) == idx),
                            None)
                if name is None:
                    continue
                pts = series[("val", name)]
                ax.plot([p[0] for p in pts], [p[1] for p in pts], style, color=f"C{k}", markersize=3,
                        label=name if prefix == "" else None)
        ax.set_title(f"validation {c} (dashed: baseline)")
        ax.set_xlabel("step")
        ax.legend(fontsize=7)
    for c in curves:
        ax = axes[i]
        i += 1
        last = max(s for (sp, m) in series if sp == "val" and m.startswith(c + "_") for s, _ in series[(sp, m)])
        def at_last(prefix):
            xs, ys = [], []
            for (sp, m), pts in series.items():
                mm = per_step.match(m)
                if sp == "val" and mm and mm.group(1) == prefix:
                    for s, v in pts:
                        if s == last:
                            xs.append(int(mm.group(3)))
                            ys.append(v)
            order = sorted(range(len(xs)), key=lambda k: xs[k])
            return [xs[k] for k in order], [ys[k] for k in order]
        x, y = at_last(c)
        ax.plot(x, y, "o-", label="model")
        for b in BASELINES:
            bx, by = at_last(b + c)
            if bx:
                ax.plot(bx, by, "s--", label=b.rstrip("_").replace("_", "-"))
        ax.set_title(f"{c} per step (step {last})")
        ax.set_xlabel("h" if c.startswith(("track_err", "tracked_better")) else "predicted step")
        ax.legend(fontsize=7)
    for ax in axes[i:]:
        ax.axis("off")
    fig.tight_layout()
    fig.savefig(out, dpi=90)
    print(out)


if __name__ == "__main__":
    main()
