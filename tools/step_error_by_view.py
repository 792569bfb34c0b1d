#!/usr/bin/env python3
"""The predictor's first-step error on the moved objects, split by where the
gripper is (between the camera and the object; at the object), per object along
the true motion, and the predicted frame's own error there (#40; docs/experiments.md).

A run folder's network (tools/bench/pytorch_twin.py's PyTorch copy of it) predicts
one step from every window of the given trajectories: a bilinear delta at each
object's recorded centre in the last context frame, moved by the model, scored
like the trainer's obj_dist against the recorded centre one frame later and
against the delta left in place, for the objects that moved more than 1 px. The
camera is calibrated from the data itself (a direct linear transform from the
objects' 3-D centres to their pixels); the gripper's fingertip is its recorded
state, its body the 7 cm above it. "In front": the object's pixel within
--near px of the gripper's projected body in the predicted frame or the one
before, and the gripper nearer the camera. "At it": the fingertips within
--reach m of the object's centre at the start or the end of the step.

    tools/step_error_by_view.py --run models/sim_push/predictor --data /tmp/vmpc_data/sim_push --trajectories 300
"""
import argparse
import glob
import os
import sys

import h5py
import numpy as np
import torch

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "bench"))
import pytorch_twin  # noqa: E402

GRIPPER_HEIGHT = 0.07  # m of gripper body above the fingertips (the fingers' length)
FAR_PX = 2.0  # objects moved further than this in the step: where their distribution's mass lies


def fail(msg):
    print(f"step_error_by_view.py: {msg}", file=sys.stderr)
    sys.exit(2)


def calibrate(points, pixels):
    """A 3×4 projection from world points [n, 3] to pixels [n, 2] (DLT, least squares)."""
    rows = []
    for (X, Y, Z), (u, v) in zip(points, pixels):
        rows.append([X, Y, Z, 1, 0, 0, 0, 0, -u * X, -u * Y, -u * Z, -u])
        rows.append([0, 0, 0, 0, X, Y, Z, 1, -v * X, -v * Y, -v * Z, -v])
    _, _, vt = np.linalg.svd(np.asarray(rows))
    P = vt[-1].reshape(3, 4)
    centre = np.linalg.svd(P)[2][-1]
    return P, centre[:3] / centre[3]


def project(P, xyz):
    h = np.concatenate([xyz, np.ones(xyz.shape[:-1] + (1,))], -1) @ P.T
    return h[..., :2] / h[..., 2:3]


def splat(points, H, W):
    """Bilinear deltas [N, K, H, W] at points [N, K, 2] (x, y), as vmpc's SplatPoints."""
    N, K = points.shape[:2]
    out = torch.zeros(N, K, H * W)
    x, y = points[..., 0].clamp(0, W - 1), points[..., 1].clamp(0, H - 1)
    x0, y0 = x.floor().clamp(max=W - 2), y.floor().clamp(max=H - 2)
    fx, fy = x - x0, y - y0
    for dx, dy, w in ((0, 0, (1 - fx) * (1 - fy)), (1, 0, fx * (1 - fy)), (0, 1, (1 - fx) * fy), (1, 1, fx * fy)):
        idx = ((y0 + dy) * W + (x0 + dx)).long()
        out.scatter_add_(2, idx.unsqueeze(-1), w.unsqueeze(-1))
    return out.view(N, K, H, W)


def segment_distance(p, a, b):
    """Distance of points p [..., 2] from segments a–b [..., 2]."""
    ab = b - a
    t = np.clip(((p - a) * ab).sum(-1) / np.maximum((ab * ab).sum(-1), 1e-9), 0, 1)
    return np.linalg.norm(p - (a + t[..., None] * ab), axis=-1)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--run", required=True)
    ap.add_argument("--data", required=True)
    ap.add_argument("--trajectories", type=int, default=300, help="the last N trajectories by name")
    ap.add_argument("--near", type=float, default=2.0, help="px from the gripper's projected body")
    ap.add_argument("--reach", type=float, default=0.06, help="m: fingertips this near the object's centre")
    ap.add_argument("--threads", type=int, default=1)
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    files = sorted(glob.glob(os.path.join(args.data, "traj_*.h5")))[-args.trajectories:]
    if not files:
        fail(f"{args.data}: no traj_*.h5 files")
    twin = pytorch_twin.load(args.run)
    with open(os.path.join(args.run, "predictor.toml"), "rb") as f:
        norm = pytorch_twin.tomllib.load(f)["normalization"]
    a_mean, a_std = np.array(norm["action_mean"]), np.array(norm["action_std"])
    s_mean, s_std = np.array(norm["state_mean"]), np.array(norm["state_std"])

    trajs = []
    for fn in files:
        with h5py.File(fn, "r") as f:
            trajs.append({k: f[k][:] for k in ("images", "actions", "states", "obj_pixels", "obj_poses")})
    pts = np.concatenate([t["obj_poses"][:, :, :3].reshape(-1, 3) for t in trajs[:50]])
    pix = np.concatenate([t["obj_pixels"][:, 0].reshape(-1, 2) for t in trajs[:50]])
    P, cam = calibrate(pts, pix)
    fit = np.linalg.norm(project(P, pts) - pix, axis=-1)
    print(f"camera calibrated from {len(pts)} object centres: reprojection error median {np.median(fit):.3f} px, "
          f"max {fit.max():.3f} px; camera at {np.round(cam, 3).tolist()}")

    H, W = twin.H, twin.W
    rows = []  # per moved object: error, stay-put, in front
    batch = []

    def flush():
        if not batch:
            return
        ctx = torch.tensor(np.stack([b[0] for b in batch]), dtype=torch.float32)
        st = torch.tensor(np.stack([b[1] for b in batch]), dtype=torch.float32)
        ac = torch.tensor(np.stack([b[2] for b in batch]), dtype=torch.float32)
        start = torch.tensor(np.stack([b[3] for b in batch]), dtype=torch.float32)
        goal = torch.tensor(np.stack([b[4] for b in batch]), dtype=torch.float32)
        n = ctx.size(0)
        nxt = torch.tensor(np.stack([b[8] for b in batch]), dtype=torch.float32)
        with torch.no_grad():
            frames, dists, _, _, _ = twin(ctx, torch.zeros(n, dtype=torch.long), st, ac, splat(start, H, W),
                                          pytorch_twin.noise_for(twin, n, 1))
            # the frame's error around each object's new centre (5×5 px), the model's and copy-last's
            err_img = (frames[:, 0] - nxt).abs().mean(1)  # [n, H, W]
            err_copy = (ctx[:, 1] - nxt).abs().mean(1)
            err = pytorch_twin.expected_distance(dists[:, 0], goal)
            still = pytorch_twin.expected_distance(splat(start, H, W), goal)
            xs = torch.arange(W, dtype=torch.float32).view(1, 1, 1, W)
            ys = torch.arange(H, dtype=torch.float32).view(1, 1, H, 1)
            mean = torch.stack([(dists[:, 0] * xs).sum((-2, -1)), (dists[:, 0] * ys).sum((-2, -1))], -1)
            truth = goal - start
            gain = ((mean - start) * truth).sum(-1) / (truth * truth).sum(-1).clamp_min(1e-9)
            # the distribution's mass within 1 px of where the object was and of where it went
            grid = torch.stack(torch.broadcast_tensors(xs, ys), -1)  # [1, 1, H, W, 2]
            near = lambda q: ((grid - q[:, :, None, None, :]).norm(dim=-1) <= 1.0).float()
            left = (dists[:, 0] * near(start)).sum((-2, -1))
            arrived = (dists[:, 0] * near(goal)).sum((-2, -1))
        for i, b in enumerate(batch):
            for k in range(start.size(1)):
                if b[5][k]:
                    x, y = int(round(goal[i, k, 0].item())), int(round(goal[i, k, 1].item()))
                    win = (slice(max(y - 2, 0), y + 3), slice(max(x - 2, 0), x + 3))
                    rows.append((err[i, k].item(), still[i, k].item(), b[6][k], gain[i, k].item(), b[7][k],
                                 err_img[i][win].mean().item(), err_copy[i][win].mean().item(), left[i, k].item(),
                                 arrived[i, k].item(), truth[i, k].norm().item()))
        batch.clear()

    for t in trajs:
        imgs = t["images"][:, 0].astype(np.float32).transpose(0, 3, 1, 2) / 255.0  # [L, 3, H, W]
        L = imgs.shape[0]
        tip = t["states"][:, :3]
        top = tip + np.array([0, 0, GRIPPER_HEIGHT])
        g0, g1 = project(P, tip), project(P, top)
        for t0 in range(L - 2):
            s, g = t["obj_pixels"][t0 + 1, 0], t["obj_pixels"][t0 + 2, 0]
            inside = lambda q: (q[:, 0] >= 0) & (q[:, 0] <= W - 1) & (q[:, 1] >= 0) & (q[:, 1] <= H - 1)
            moved = inside(s) & inside(g) & (np.linalg.norm(g - s, axis=-1) > 1.0)
            obj = t["obj_poses"][t0 + 2, :, :3]
            front = np.zeros(len(s), bool)
            for f in (t0 + 1, t0 + 2):
                near = segment_distance(t["obj_pixels"][f, 0], g0[f][None], g1[f][None]) < args.near
                nearer = np.linalg.norm(tip[f] - cam) < np.linalg.norm(t["obj_poses"][f, :, :3] - cam, axis=-1)
                front |= near & nearer
            # the fingertips' horizontal distance from the object's centre over the step
            # (start, end): the pusher at the object or not
            reach = np.minimum(np.linalg.norm(tip[t0 + 1, :2] - t["obj_poses"][t0 + 1, :, :2], axis=-1),
                               np.linalg.norm(tip[t0 + 2, :2] - obj[:, :2], axis=-1))
            batch.append((imgs[t0:t0 + 2], (t["states"][t0 + 1] - s_mean) / s_std,
                          ((t["actions"][t0 + 1] - a_mean) / a_std)[None], s, g, moved, front, reach, imgs[t0 + 2]))
            if len(batch) == 256:
                flush()
    flush()
    if not rows:
        fail("no object moved more than 1 px in one step in these trajectories")
    r = np.array(rows)
    print(f"{len(files)} trajectories, {len(r)} object-steps moved more than 1 px (step 1, one-step rollouts)")
    print(f"| objects | n | obj_dist / stay-put (px) | ratio | moved > {FAR_PX:g} px: mass left behind / arrived |")
    print("|---|---:|---:|---:|---:|")
    for name, m in (("all", np.ones(len(r), bool)), ("gripper in front", r[:, 2] > 0), ("the others", r[:, 2] == 0),
                    (f"fingertips within {args.reach} m of the centre", r[:, 4] < args.reach),
                    ("farther: sliding, or pushed through another object", r[:, 4] >= args.reach)):
        if m.any():
            e, sp = r[m, 0].mean(), r[m, 1].mean()
            f = m & (r[:, 9] > FAR_PX)
            mass = f"{r[f, 7].mean():.2f} / {r[f, 8].mean():.2f}" if f.any() else "–"
            print(f"| {name} | {m.sum()} | {e:.2f} / {sp:.2f} | {e / sp:.2f} | {mass} |")
    print(f"the predicted frame around the moved objects' new centres (5x5 px, mean |error|): "
          f"{r[:, 5].mean():.4f} against copy-last's {r[:, 6].mean():.4f} ({r[:, 5].mean() / r[:, 6].mean():.2f}x)")
    # how much of each object's motion the distribution's mean makes along it
    edges = [-np.inf, 0.0, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5, np.inf]
    counts, _ = np.histogram(r[:, 3], bins=edges)
    labels = ["< 0", "0-0.25", "0.25-0.5", "0.5-0.75", "0.75-1", "1-1.25", "1.25-1.5", "> 1.5"]
    print("share of the true motion made along it, per object: " +
          ", ".join(f"{l} {100 * c / len(r):.0f} %" for l, c in zip(labels, counts)))
    # whether the distribution splits (part left behind, part moved all the way) or moves as one, part of the way
    far = r[:, 9] > FAR_PX
    if far.any():
        left, arrived = r[far, 7], r[far, 8]
        print(f"objects moved more than {FAR_PX:g} px ({far.sum()}): mass within 1 px of where the object was {left.mean():.2f}, "
              f"of where it went {arrived.mean():.2f}, elsewhere {1 - left.mean() - arrived.mean():.2f}; "
              f"objects with more than half the mass left behind {100 * (left > 0.5).mean():.0f} %, "
              f"more than half arrived {100 * (arrived > 0.5).mean():.0f} %")


if __name__ == "__main__":
    main()
