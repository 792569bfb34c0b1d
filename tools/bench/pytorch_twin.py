#!/usr/bin/env python3
"""The vmpc video predictor written in PyTorch: the peer that vmpc's speed is
measured against (tools/bench/vs_pytorch.sh, issue "Throughput").

It loads the weights of a vmpc run folder (model.pt, written by LibTorch's
torch::save, read with torch.jit.load) and the options of its predictor.toml,
and runs the same computation as libs/predictor/src/video_predictor.cc — the
flow transform with first- and previous-frame backgrounds, the latent (nz >= 0;
the fixed or the learned prior, the inference network in training), one network
for every camera — eagerly, or traced and frozen with TorchScript.  The workloads (plan<S>, train<B>) are those of
tools/bench/vs_pytorch_bench.cc.

  pytorch_twin.py --run models/sim_push/predictor --check /tmp/check.pt   # outputs equal within 1e-5?
  pytorch_twin.py --run models/sim_push/predictor --time plan400,train16 --mode eager|script [--repeats 5] [--threads 2]

Needs Debian's python3-torch (apt install python3-torch).
"""
import argparse
import sys
import time
import tomllib

import torch
import torch.nn.functional as F

HORIZON = 15


def fail(msg):
    print(f"pytorch_twin.py: {msg}", file=sys.stderr)
    sys.exit(2)


class Twin(torch.nn.Module):
    """VideoPredictorImpl::forward for transform = flow, shared views."""

    def __init__(self, model, weights):
        super().__init__()
        if model["transform"] != "flow" or not model.get("shared_views", True):
            fail("the twin covers transform = \"flow\", shared_views = true; this run has "
                 f"transform = {model['transform']!r}, shared_views = {model.get('shared_views', True)}")
        if model.get("carry_flows", False):
            fail("the twin does not carry the flows on; this run has carry_flows = true")
        self.nz = model["nz"]
        self.learned_prior = self.nz > 0 and model.get("prior", "fixed") == "learned"
        self.latent_levels = min(len(model["encoder_widths"]), 3)
        self.H, self.W = model["height"], model["width"]
        self.cameras = model["num_cameras"]
        self.nf = model["num_flows"]
        self.levels = len(model["encoder_widths"])
        self.lstm = list(model["encoder_lstm"])
        # conv-LSTMs added to a level's output through a per-channel scale (empty lists: none)
        self.enc_added = list(model.get("encoder_added_lstm", [])) or [0] * self.levels
        self.dec_added = list(model.get("decoder_added_lstm", [])) or [0] * (self.levels - 1)
        self.layer_norm = model["layer_norm"]
        self.full_res_head = model.get("full_res_head", 0)  # a full-resolution refinement of the heads (0: none)
        self.condition_all_levels = model.get("condition_all_levels", False)  # the action etc. at every level
        self.previous_frame_input = model.get("previous_frame_input", False)  # the encoder reads the frame before too
        self.pad = model["kernel_size"] // 2
        self.keep_frames = True  # False: frames not stacked (the planner's cost reads distributions)
        self.p = torch.nn.ParameterDict({k.replace(".", "__"): torch.nn.Parameter(v.detach().clone())
                                         for k, v in weights.items()})
        xs = torch.arange(self.W, dtype=torch.float32).view(1, self.W).expand(self.H, self.W)
        ys = torch.arange(self.H, dtype=torch.float32).view(self.H, 1).expand(self.H, self.W)
        self.register_buffer("pixels", torch.stack([xs, ys]).unsqueeze(0))  # [1, 2, H, W]
        self.register_buffer("scale", torch.tensor([2.0 / max(self.W - 1, 1), 2.0 / max(self.H - 1, 1)]))

    def w(self, name):
        return self.p[name.replace(".", "__")]

    def conv(self, name, x, stride=1):
        return F.conv2d(x, self.w(name + ".weight"), self.w(name + ".bias"), stride=stride, padding=self.pad)

    def lstm_cell(self, name, x, state):
        if state is None:
            hidden = self.w(name + ".gates.weight").size(0) // 4
            h = torch.zeros(x.size(0), hidden, x.size(2), x.size(3))
            c = torch.zeros_like(h)
        else:
            h, c = state
        g = self.conv(name + ".gates", torch.cat([x, h], 1))
        if self.layer_norm:
            g = F.group_norm(g, 1, self.w(name + ".norm.weight"), self.w(name + ".norm.bias"))
        i, f, o, u = g.chunk(4, 1)
        c = torch.sigmoid(f + 1.0) * c + torch.sigmoid(i) * torch.tanh(u)
        h = torch.sigmoid(o) * torch.tanh(c)
        return h, c

    def plus_added(self, name, h, states, i):
        """h + scale * (the added conv-LSTM's h), as VideoPredictorImpl's plus_added"""
        states[i] = self.lstm_cell(name + "_lstm", h, states[i])
        return h + self.w(name + "_scale").view(1, -1, 1, 1) * states[i][0]

    def latent(self, x0, x1, noise, prior):
        """q(z | x_t, x_t+1), reparameterised; the KL to the prior (N(0, I) or learned)."""
        h = torch.cat([x0, x1], 1)
        for i in range(self.latent_levels):
            h = self.act(self.conv(f"q_convs.{i}", h, stride=2))
        stats = F.linear(h.mean((2, 3)), self.w("q_head.weight"), self.w("q_head.bias"))
        mu, logvar = stats[:, :self.nz], stats[:, self.nz:].clamp(-8, 8)
        if prior is not None:
            mu_p, logvar_p = prior
            kl = 0.5 * (logvar_p - logvar + (logvar.exp() + (mu - mu_p).pow(2)) / logvar_p.exp() - 1)
        else:
            kl = 0.5 * (mu.pow(2) + logvar.exp() - 1 - logvar)
        return mu + (0.5 * logvar).exp() * noise, kl.sum(1).mean()

    def prior(self, x, state):
        """p(z | x_<t): frame encoder, LSTM cell, head -> (mu, logvar), new state."""
        h = x
        for i in range(self.latent_levels):
            h = self.act(self.conv(f"p_convs.{i}", h, stride=2))
        h = h.mean((2, 3))
        if state is None:
            hidden = self.w("p_lstm.weight_hh").size(1)
            state = (torch.zeros(h.size(0), hidden), torch.zeros(h.size(0), hidden))
        hx, cx = torch._VF.lstm_cell(h, state, self.w("p_lstm.weight_ih"), self.w("p_lstm.weight_hh"),
                                     self.w("p_lstm.bias_ih"), self.w("p_lstm.bias_hh"))
        stats = F.linear(hx, self.w("p_head.weight"), self.w("p_head.bias"))
        return (stats[:, :self.nz], stats[:, self.nz:].clamp(-8, 8)), (hx, cx)

    @staticmethod
    def act(x):
        return F.leaky_relu(x, 0.2)

    @staticmethod
    def up(x, H, W):
        return F.interpolate(x, size=(H, W), mode="bilinear", align_corners=False)

    def forward(self, context, camera, state, actions, distributions, noise, targets=None):
        """noise [N, T, nz]: the latent draws (vmpc draws them from the call's seed; see noise_for)"""
        N, T, H, W, nf = context.size(0), actions.size(1), self.H, self.W, self.nf
        cam = F.embedding(camera, self.w("camera_embedding.weight")) if "camera_embedding__weight" in self.p \
            else torch.zeros(N, 0)
        lstm_state = [None] * self.levels
        enc_added_state, dec_added_state = [None] * self.levels, [None] * (self.levels - 1)
        tv = torch.zeros(())
        kl = torch.zeros(())
        prior_state = None
        first = context[:, 1]
        x_prev = context[:, 0]
        x = x_prev
        p_first = p_prev = p = distributions
        s = state
        frames, dists, states = [], [], []
        for step in range(T + 1):
            a = torch.zeros(N, 4) if step == 0 else actions[:, step - 1]
            z = torch.zeros(N, self.nz)
            if self.nz > 0 and step > 0:
                prior = None
                if self.learned_prior:
                    prior, prior_state = self.prior(x, prior_state)  # from the frame fed in now
                if targets is not None:
                    now = context[:, 1] if step == 1 else targets[:, step - 2]
                    z, k = self.latent(now, targets[:, step - 1], noise[:, step - 1], prior)
                    kl = kl + k
                else:
                    z = prior[0] + (0.5 * prior[1]).exp() * noise[:, step - 1] if prior else noise[:, step - 1]
            skips = []
            h = torch.cat([x, x_prev], 1) if self.previous_frame_input else x
            for i in range(self.levels):
                h = self.act(self.conv(f"enc_convs.{i}", h, stride=2))
                if i == self.levels - 1 or self.condition_all_levels:
                    cond = torch.cat([a, s, cam, z], 1)
                    h = torch.cat([h, cond[:, :, None, None].expand(N, cond.size(1), h.size(2), h.size(3))], 1)
                if self.lstm[i]:
                    lstm_state[i] = self.lstm_cell(f"enc_lstms.{i}", h, lstm_state[i])
                    h = lstm_state[i][0]
                else:
                    h = self.act(self.conv(f"enc_lstms.{i}", h))
                if self.enc_added[i]:
                    h = self.plus_added(f"enc_added_{i}", h, enc_added_state, i)
                skips.append(h)
            if step == 0:
                x_prev, x = x, context[:, 1]
                continue
            d = skips[-1]
            for j in range(self.levels - 1):
                skip = skips[self.levels - 2 - j]
                d = self.act(self.conv(f"dec_convs.{j}", torch.cat([self.up(d, skip.size(2), skip.size(3)), skip], 1)))
                if self.dec_added[j]:
                    d = self.plus_added(f"dec_added_{j}", d, dec_added_state, j)
            s_next = s + F.linear(skips[-1].mean((2, 3)), self.w("state_head.weight"), self.w("state_head.bias"))
            M = 2 * nf + 2
            mask_logits = self.up(self.conv("mask_head", d), H, W)
            flows = self.up(self.conv("flow_head", d), H, W) * 2.0
            if self.full_res_head:
                residual = self.conv("full_res_out", self.act(self.conv("full_res_conv",
                                                                        torch.cat([self.up(d, H, W), x], 1))))
                mask_logits = mask_logits + residual[:, :M]
                flows = flows + residual[:, M:]
            mask = torch.softmax(mask_logits, 1)
            # accumulated with addcmul as vmpc does (one rounding per term: equal outputs)
            y = torch.addcmul(first * mask[:, M - 2:M - 1], x, mask[:, M - 1:M])
            pn = torch.addcmul(p_first * mask[:, M - 2:M - 1], p, mask[:, M - 1:M])
            flows = flows.view(N, 2 * nf, 2, H, W)
            if targets is not None:
                tv = tv + (flows[:, :, :, 1:] - flows[:, :, :, :-1]).abs().mean() + \
                    (flows[:, :, :, :, 1:] - flows[:, :, :, :, :-1]).abs().mean()
            K = p.size(1)
            for j in range(2):
                img, dist = (x, p) if j == 0 else (x_prev, p_prev)
                fl = flows[:, j * nf:(j + 1) * nf].reshape(N * nf, 2, H, W)
                grid = ((self.pixels + fl).permute(0, 2, 3, 1) * self.scale - 1.0)
                both = torch.cat([img, dist], 1)
                both = both.unsqueeze(1).expand(N, nf, 3 + K, H, W).reshape(N * nf, 3 + K, H, W)
                moved = F.grid_sample(both, grid, mode="bilinear", padding_mode="border",
                                      align_corners=True).view(N, nf, 3 + K, H, W)
                for f in range(nf):
                    m = mask[:, j * nf + f:j * nf + f + 1]
                    y = torch.addcmul(y, moved[:, f, :3], m)
                    pn = torch.addcmul(pn, moved[:, f, 3:], m)
            total = pn.sum((-2, -1), keepdim=True)
            pn = torch.where(total > 1e-12, pn / total.clamp_min(1e-12), torch.full_like(pn, 1.0 / (H * W)))
            frames.append(y)
            states.append(s_next)
            dists.append(pn)
            p_prev, p = p, pn
            x_prev, x = x, y
            s = s_next
        out_frames = torch.stack(frames, 1) if self.keep_frames else torch.empty(0)
        return out_frames, torch.stack(dists, 1), torch.stack(states, 1), tv / T, kl


def expected_distance(dist, goals):  # [N, K, H, W], [N, K, 2] -> [N, K]
    H, W = dist.shape[-2:]
    xs = torch.arange(W, dtype=torch.float32).view(1, 1, 1, W)
    ys = torch.arange(H, dtype=torch.float32).view(1, 1, H, 1)
    dx = xs - goals[..., 0, None, None]
    dy = ys - goals[..., 1, None, None]
    return (dist * (dx * dx + dy * dy).sqrt()).sum((-2, -1))


def loss_of(out, targets, target_states, goals):
    frames, dists, states, tv, kl = out
    N, T, K, H, W = dists.shape
    obj = expected_distance(dists.reshape(N * T, K, H, W), goals.reshape(N * T, K, 2)).mean()
    return (frames - targets).abs().mean() + 1e-3 * tv + 1e-3 * (states - target_states).pow(2).mean() + \
        2e-3 * obj + 1e-3 * kl


def noise_for(twin, N, T, seed=0):
    """The latent draws of a vmpc call with this seed: at::randn([N, T, nz]) from a CPU generator."""
    if twin.nz == 0:
        return torch.zeros(N, T, 0)
    return torch.randn(N, T, twin.nz, generator=torch.Generator().manual_seed(seed))


def load(run):
    try:
        with open(f"{run}/predictor.toml", "rb") as f:
            model = tomllib.load(f)["model"]
    except (OSError, KeyError, tomllib.TOMLDecodeError) as e:
        fail(f"{run}/predictor.toml: {e}")
    weights = dict(torch.jit.load(f"{run}/model.pt").named_parameters())
    return Twin(model, weights)


def inputs(twin, N, K, train):
    """Random inputs of the bench's shapes (the timing does not depend on the values)."""
    g = torch.Generator().manual_seed(1)
    H, W = twin.H, twin.W
    pts = torch.rand(N, K, 2, generator=g) * torch.tensor([W - 1.0, H - 1.0])
    dist = torch.zeros(N, K, H * W)
    idx = (pts[..., 1].round() * W + pts[..., 0].round()).long()
    dist.scatter_(2, idx.unsqueeze(2), 1.0)
    x = dict(context=torch.rand(N, 2, 3, H, W, generator=g), camera=torch.arange(N) % twin.cameras,
             state=torch.randn(N, 5, generator=g), actions=torch.randn(N, HORIZON, 4, generator=g),
             distributions=dist.view(N, K, H, W))
    if train:
        x["targets"] = torch.rand(N, HORIZON, 3, H, W, generator=g)
        x["target_states"] = torch.randn(N, HORIZON, 5, generator=g)
        x["goals"] = torch.rand(N, HORIZON, K, 2, generator=g) * torch.tensor([W - 1.0, H - 1.0])
    return x


def set_layout(twin, memory_format):
    for p in twin.parameters():
        if p.dim() == 4:
            p.data = p.data.contiguous(memory_format=memory_format)


def check(twin, path):
    d = torch.load(path)
    worst = 0.0

    def compare(name, a, b, tol, bound=1e-5):
        nonlocal worst
        err = (a - b).abs().max().item()
        ref = max(b.abs().max().item(), 1e-12)
        rel = err / ref
        if bound == 1e-5:
            worst = max(worst, rel if tol == "rel" else err)
        ok = (rel <= bound) if tol == "rel" else (err <= bound)
        print(f"  {name:40s} max |diff| {err:.2e} ({'relative ' + format(rel, '.2e') if tol == 'rel' else 'absolute'})"
              f"{'' if ok else f'  <-- over {bound:.0e}'}")
        return ok

    ok = True
    with torch.no_grad():
        set_layout(twin, torch.channels_last)  # as vmpc's planner holds its weights (LearnedPredictor)
        n = d["plan.context"].size(0)
        out = twin(d["plan.context"], torch.arange(n) % twin.cameras, d["plan.state"],
                   d["plan.actions"], d["plan.distributions"], noise_for(twin, n, HORIZON))
    # the planner reads the distributions and states; its frames are fed back, not
    # returned, and a change of the convolutions' summation order (another weight
    # layout) moves the 15th by up to ~5e-5: they are held to 1e-4
    ok &= compare("plan frames (fed back, not returned)", out[0], d["plan.out.frames"], "abs", 1e-4)
    ok &= compare("plan distributions", out[1], d["plan.out.distributions"], "abs")
    ok &= compare("plan states", out[2], d["plan.out.states"], "abs")
    with torch.no_grad():
        set_layout(twin, torch.contiguous_format)  # as vmpc's trainer
    twin.zero_grad()
    n = d["train.context"].size(0)
    out = twin(d["train.context"], torch.arange(n) % twin.cameras, d["train.state"],
               d["train.actions"], d["train.distributions"], noise_for(twin, n, HORIZON), d["train.targets"])
    loss = loss_of(out, d["train.targets"], d["train.target_states"], d["train.goals"])
    loss.backward()
    ok &= compare("train loss", loss.detach(), d["train.out.loss"], "abs")
    for key in sorted(k for k in d.keys() if k.startswith("train.grad.")):
        name = key[len("train.grad."):]
        ok &= compare("grad " + name, twin.w(name).grad, d[key], "rel")
    print(f"twin check: {'equal within 1e-5' if ok else 'DIFFERENT'} (worst {worst:.2e}; the planner's frames within 1e-4)")
    return ok


def timed(twin, workloads, mode, repeats):
    for w in workloads:
        plan = w.startswith("plan")
        try:
            n = int(w[4:] if plan else w[5:])
        except ValueError:
            fail(f"--time: {w!r} is not plan<samples> or train<batch>")
        n *= twin.cameras  # a sample (a trajectory) is one sequence per camera
        x = inputs(twin, n, 1 if plan else 2, not plan)
        args = (x["context"], x["camera"], x["state"], x["actions"], x["distributions"], noise_for(twin, n, HORIZON))
        best = float("inf")
        twin.keep_frames = not plan  # as vmpc's planner: no frames returned
        if plan:
            with torch.no_grad():
                fn = twin
                if mode == "script":
                    fn = torch.jit.freeze(torch.jit.trace(twin.eval(), args, check_trace=False).eval())
                fn(*args)
                fn(*args)  # warm-up (the profiling executor optimises on the second call)
                for _ in range(repeats):
                    t = time.perf_counter()
                    fn(*args)
                    best = min(best, time.perf_counter() - t)
        else:
            targs = args + (x["targets"],)
            fn = twin
            if mode == "script":  # frozen modules have no parameters to train: trace only
                fn = torch.jit.trace(twin.train(), targs, check_trace=False)
            adam = torch.optim.Adam(twin.parameters(), lr=3e-4)

            def step():
                loss = loss_of(fn(*targs), x["targets"], x["target_states"], x["goals"])
                adam.zero_grad()
                loss.backward()
                adam.step()
            step()
            step()
            for _ in range(repeats):
                t = time.perf_counter()
                step()
                best = min(best, time.perf_counter() - t)
        print(f"{w} {best:.6f}", flush=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--run", required=True, help="a vmpc predictor run folder (model.pt, predictor.toml)")
    ap.add_argument("--check", help="a file written by bench_vs_pytorch --export: compare outputs and gradients")
    ap.add_argument("--time", help="comma-separated workloads: plan<samples>, train<batch>")
    ap.add_argument("--mode", choices=["eager", "script"], default="eager")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--threads", type=int, default=0, help="intra-op threads (0 = PyTorch's default)")
    a = ap.parse_args()
    if bool(a.check) == bool(a.time):
        fail("needs one of --check FILE or --time LIST")
    if a.threads > 0:
        torch.set_num_threads(a.threads)
    twin = load(a.run)
    if a.check:
        sys.exit(0 if check(twin, a.check) else 1)
    timed(twin, a.time.split(","), a.mode, max(1, a.repeats))


if __name__ == "__main__":
    main()
