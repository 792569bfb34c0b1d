#!/usr/bin/python3
"""How well the simulator's own state predicts the objects' pixel motion: an MLP
from the recorded state (end-effector state and its last change, every object's
pixel centre and its last change, with --inputs poses also every object's 3-D
pose and its last change) and the next H actions to every object's pixel
displacement H steps on, trained with the expected-distance loss the predictor's
object term uses, scored like the trainer's obj_dist: the mean error on the
objects that moved more than 1 px, as a ratio of standing still, on the first 5 %
of the trajectories (held out).

A second opinion on the predictor's ratios, not a bound: the MLP is a weak
learner for long horizons (it has no model of contact, only a flat input), so a
low ratio says the motion is predictable from the state, a high one proves
nothing.  docs/experiments.md (2026-12-24, "the objects at rest") has its numbers.

    tools/state_motion_mlp.py --data /tmp/vmpc_data/sim_push --horizon 1 --inputs poses

Needs python3-torch and python3-h5py (apt).  Seeded; one thread by default.
"""
import argparse
import glob
import os
import sys

import h5py
import numpy as np
import torch


def load(data):
    files = sorted(glob.glob(os.path.join(data, "traj_*.h5")))
    if not files:
        sys.exit(f"state_motion_mlp.py: no traj_*.h5 in {data}; give a collected dataset directory (vmpc collect --out)")
    P, Q, S, A = [], [], [], []
    for f in files:
        with h5py.File(f, "r") as h:
            for key in ("obj_pixels", "obj_poses", "states", "actions"):
                if key not in h:
                    sys.exit(f"state_motion_mlp.py: {f} has no '{key}'; only simulated datasets record the objects")
            P.append(h["obj_pixels"][:, 0])  # the first camera
            Q.append(h["obj_poses"][:])
            S.append(h["states"][:])
            A.append(h["actions"][:])
    return np.stack(P), np.stack(Q), np.stack(S), np.stack(A)


def features(P, Q, S, A, idx, t, H, poses):
    n = len(idx)
    p, q, s, a = P[idx], Q[idx], S[idx], A[idx]
    f = [s[:, t], s[:, t] - s[:, t - 1], p[:, t].reshape(n, -1), (p[:, t] - p[:, t - 1]).reshape(n, -1),
         a[:, t:t + H].reshape(n, -1)]
    if poses:
        f += [q[:, t].reshape(n, -1), (q[:, t] - q[:, t - 1]).reshape(n, -1)]
    return np.concatenate(f, 1), (p[:, t + H] - p[:, t]).reshape(n, -1)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", required=True, help="a collected simulated dataset directory")
    ap.add_argument("--horizon", type=int, default=1, help="predicted steps H (1 to the trajectory's length - 2)")
    ap.add_argument("--inputs", choices=("pixels", "poses"), default="pixels")
    ap.add_argument("--epochs", type=int, default=6)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--threads", type=int, default=1)
    args = ap.parse_args()
    torch.manual_seed(args.seed)
    torch.set_num_threads(args.threads)
    P, Q, S, A = load(args.data)
    N, L, K = P.shape[0], P.shape[1], P.shape[2]
    H = args.horizon
    if not 1 <= H <= L - 2:
        sys.exit(f"state_motion_mlp.py: --horizon must be 1 to {L - 2} for {L}-frame trajectories, got {H}")
    nval = max(1, N // 20)
    if N - nval < 1:
        sys.exit(f"state_motion_mlp.py: {args.data} has {N} trajectories; need at least 2")

    def build(idx):
        X, Y = zip(*[features(P, Q, S, A, idx, t, H, args.inputs == "poses") for t in range(1, L - H)])
        return np.concatenate(X), np.concatenate(Y)

    Xt, Yt = build(np.arange(nval, N))
    Xv, Yv = build(np.arange(nval))
    mu, sd = Xt.mean(0), Xt.std(0) + 1e-6
    Xt, Xv = (Xt - mu) / sd, (Xv - mu) / sd
    Xt, Yt, Xv, Yv = (torch.tensor(z, dtype=torch.float32) for z in (Xt, Yt, Xv, Yv))
    net = torch.nn.Sequential(torch.nn.Linear(Xt.shape[1], 512), torch.nn.ReLU(), torch.nn.Linear(512, 512),
                              torch.nn.ReLU(), torch.nn.Linear(512, 512), torch.nn.ReLU(),
                              torch.nn.Linear(512, Yt.shape[1]))
    opt = torch.optim.Adam(net.parameters(), 1e-3)

    def score(X, Y):
        with torch.no_grad():
            err = (net(X) - Y).view(-1, K, 2).norm(dim=-1)
            motion = Y.view(-1, K, 2).norm(dim=-1)
            moved = motion > 1
            return err[moved].mean().item(), motion[moved].mean().item()

    print(f"{N - nval} training and {nval} held-out trajectories, H = {H}, inputs {args.inputs}, "
          f"{len(Xt):,} training samples")
    print("| epoch | held out: error / stay-put (px) | ratio | training ratio |")
    print("|---:|---:|---:|---:|")
    for epoch in range(args.epochs):
        if epoch == max(0, args.epochs - 3):
            for g in opt.param_groups:
                g["lr"] = 3e-4
        perm = torch.randperm(len(Xt))
        for i in range(0, len(Xt), 256):
            b = perm[i:i + 256]
            loss = (net(Xt[b]) - Yt[b]).view(-1, K, 2).norm(dim=-1).mean()
            opt.zero_grad()
            loss.backward()
            opt.step()
        e, m = score(Xv, Yv)
        te, tm = score(Xt[:200000], Yt[:200000])
        print(f"| {epoch} | {e:.2f} / {m:.2f} | {e / m:.3f} | {te / tm:.3f} |", flush=True)


if __name__ == "__main__":
    main()
