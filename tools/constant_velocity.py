#!/usr/bin/python3
"""A baseline for the predictor's first step from the data alone: each object's
pixel centre (obj_pixels, first camera) moved on by its last motion over the
context (constant velocity), scored like the evaluation's obj_dist against
leaving it where it was (stay-put), on the objects that move more than
--min-motion px in the step, split as the evaluation splits them: those at rest
over the context (at most min-motion / 2 px from the frame before) and the others.

    tools/constant_velocity.py --data DIR [--trajectories 500] [--min-motion 1.0]

Reads the last --trajectories files of DIR (the validation split's end of the set).
"""
import argparse
import glob
import sys

import h5py
import numpy as np


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--data", required=True, help="a data set folder (traj_*.h5)")
    ap.add_argument("--trajectories", type=int, default=500)
    ap.add_argument("--min-motion", type=float, default=1.0, help="px an object must move in the step to count")
    a = ap.parse_args()
    files = sorted(glob.glob(a.data + "/traj_*.h5"))[-a.trajectories:]
    if not files:
        sys.exit(f"constant_velocity.py: no traj_*.h5 in {a.data}")
    sums = {k: [0.0, 0.0, 0] for k in ("moving over the context", "at rest over the context", "all")}
    for f in files:
        with h5py.File(f, "r") as h:
            p = h["obj_pixels"][:, 0]  # [T, K, 2], the first camera
        for c in range(1, len(p) - 1):  # c: the last context frame
            start, before, truth = p[c], p[c - 1], p[c + 1]
            moved = np.linalg.norm(truth - start, axis=-1) > a.min_motion
            rest = np.linalg.norm(start - before, axis=-1) <= a.min_motion / 2
            e_cv = np.linalg.norm(2 * start - before - truth, axis=-1)
            e_sp = np.linalg.norm(start - truth, axis=-1)
            for k, sel in zip(sums, (moved & ~rest, moved & rest, moved)):
                sums[k][0] += e_cv[sel].sum()
                sums[k][1] += e_sp[sel].sum()
                sums[k][2] += int(sel.sum())
    print(f"{len(files)} trajectories of {a.data}, objects moving > {a.min_motion} px in the step:")
    for k, (cv, sp, n) in sums.items():
        if n:
            print(f"  {k:<26} n = {n:6d}  constant velocity / stay-put = {cv / n:.2f} / {sp / n:.2f} px = {cv / sp:.2f}")


if __name__ == "__main__":
    main()
