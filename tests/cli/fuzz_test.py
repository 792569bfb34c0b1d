#!/usr/bin/env python3
"""Usage: fuzz_test.py path/to/vmpc [--seed N] [--cases N] [-v].

The CLI and config fuzz test (docs/reliability.md): fixed-seed generated bad
flags, config values, paths and task files, each run in a child with a time
limit.  Every case must exit 1 with the flag, key or file named; no signal, no
backtrace, no internal error, no message longer than a screen; nothing written
outside its own folder and no --out left behind by a refused run.

Run from the repository root (the default configs are relative to it).
"""
import argparse
import concurrent.futures
import os
import random
import shutil
import struct
import subprocess
import sys
import tempfile
import tomllib
import zlib

TIMEOUT_S = 30
MAX_OUTPUT = 4000
FORBIDDEN = ["internal error", "terminate called", "Exception raised from", "Backtrace", "Segmentation fault",
             "core dumped", "Traceback"]
# the configs a subcommand can read here, with what the rest of its command line needs (the Sawyer's need a robot):
# (flag, value, the key the flag sets or None), a flag left out where its key is the one mutated
CONFIGS = {
    "configs/synth/default.toml": ("synth", []),
    "configs/collect/sim.toml": ("collect", [("--trajectories", "1", "collect.trajectories")]),
    "configs/collect/sim_push.toml": ("collect", [("--trajectories", "1", "collect.trajectories")]),
    "configs/train/predictor_small.toml": ("train-predictor", [("--data", "{data}", None),
                                                               ("--steps", "1", "train.steps")]),
    "configs/train/predictor_sim_push.toml": ("train-predictor", [("--data", "{data}", None),
                                                                  ("--steps", "1", "train.steps")]),
    "configs/train/registration_small.toml": ("train-registration", [("--data", "{data}", None),
                                                                     ("--steps", "1", "train.steps")]),
    "configs/deploy/sim.toml": ("deploy", [("--predictor", "sim", None), ("--cost", "oracle", None),
                                           ("--task-seed", "1", None), ("--dry-run", None, None)]),
    "configs/benchmark/sim_push_cpu.toml": ("benchmark", [("--predictor", "sim", None),
                                                          ("--costs", "do-nothing", "benchmark.costs"),
                                                          ("--tasks", "1", "benchmark.tasks_per_set"),
                                                          ("--steps", "1", "deploy.steps")]),
}


def rest_for(rest, key=None):
    """The command line's flags but any that sets `key`."""
    out = []
    for flag, value, sets in rest:
        if sets is not None and sets == key:
            continue
        out += [flag] + ([value] if value is not None else [])
    return out


# integer flags: (subcommand, the rest of a valid command line, flag, its config key or None)
INT_FLAGS = [
    ("synth", [], "--trajectories", "synth.trajectories"),
    ("synth", [], "--seed", "synth.seed"),
    ("synth", [], "--cameras", "synth.num_cameras"),
    ("synth", [], "--threads", None),
    ("collect", ["--config", "configs/collect/sim.toml"], "--trajectories", "collect.trajectories"),
    ("collect", ["--config", "configs/collect/sim.toml"], "--workers", "collect.workers"),
    ("collect", ["--config", "configs/collect/sim.toml"], "--seed", "collect.seed"),
    ("train-predictor", ["--data", "{data}"], "--steps", "train.steps"),
    ("train-registration", ["--data", "{data}"], "--steps", "train.steps"),
    ("deploy", ["--predictor", "sim", "--cost", "oracle", "--task-seed", "1"], "--seed", "deploy.seed"),
    ("deploy", ["--predictor", "sim", "--cost", "oracle", "--task-seed", "1"], "--steps", "deploy.steps"),
    ("deploy", ["--predictor", "sim", "--cost", "oracle"], "--task-seed", None),
    ("benchmark", ["--predictor", "sim", "--costs", "do-nothing", "--tasks", "1"], "--workers", "benchmark.workers"),
    ("benchmark", ["--predictor", "sim", "--costs", "do-nothing", "--tasks", "1"], "--steps", "deploy.steps"),
    ("make-task", ["--task-seed", "1"], "--task-seed", None),
]
BAD_INTS = ["abc", "", "1.5", "99999999999999999999", "-99999999999999999999", "\u0663", "0x10", "1e3", "7x", "-",
            "nan", "-1"]
HUGE = "x" * 100_000  # one argument may hold 128 kB


class Case:
    def __init__(self, name, argv, needles, out=True):
        self.name, self.argv, self.needles, self.out = name, argv, needles, out


def png(width, height):
    """A valid RGB PNG of the given size (zlib only)."""
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xffffffff)
    rows = b"".join(b"\0" + b"\x80" * (3 * width) for _ in range(height))
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b""))


def toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return '"' + v + '"'
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    return repr(v)


def load_config(path):
    """A config as vmpc reads it: its includes first (relative to it), its own keys over them."""
    with open(path, "rb") as f:
        own = tomllib.load(f)
    out = {}
    includes = own.pop("include", [])
    for name in [includes] if isinstance(includes, str) else includes:
        merge(out, load_config(os.path.normpath(os.path.join(os.path.dirname(path), name))))
    merge(out, own)
    return out


def merge(base, over):
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(base.get(k), dict):
            merge(base[k], v)
        else:
            base[k] = v


def leaves(table, prefix=""):
    for k, v in table.items():
        key = prefix + k
        if isinstance(v, dict):
            yield from leaves(v, key + ".")
        else:
            yield key, v


def wrong_values(v):
    """Values of the wrong type or out of every key's domain, as --set writes them."""
    if isinstance(v, bool):
        return ["'yes'", "1", "[true]"]
    if isinstance(v, int):
        return ["'wide'", "1.5", "[1]", "true", "99999999999999999999", "'" + HUGE + "'"]
    if isinstance(v, float):
        return ["'wide'", "nan", "inf", "-inf", "[0.5]", "true", "'" + HUGE + "'"]
    if isinstance(v, str):
        return ["7", "['a']", "true", "{a = 1}"]
    if isinstance(v, list):
        if v and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v):
            return ["7", "['x']", "[nan]" if any(isinstance(x, float) for x in v) else "[1.5e400]", "[[1]]"]
        return ["7", "[1, 2]", "'x'"]
    return ["'x'"]


def generate(rng, n_set):
    cases = []
    # integer flags
    for sub, rest, flag, key in INT_FLAGS:
        for bad in rng.sample(BAD_INTS, 2):
            if bad == "-1" and flag in ("--task-seed",):
                continue
            needles = [flag] + ([key] if key else [])
            cases.append(Case(f"{sub} {flag} {bad[:12]!r}", [sub, *rest, flag, bad], needles))
    # config values through --set (the key named), and unknown keys
    pool = []
    for path, (sub, rest) in CONFIGS.items():
        cfg = load_config(path)
        for key, v in leaves(cfg):
            for bad in wrong_values(v):
                pool.append((path, sub, rest_for(rest, key), key, bad))
    for path, sub, extra, key, bad in rng.sample(pool, min(n_set, len(pool))):
        cases.append(Case(f"{path} --set {key}={bad[:16]}", [sub, "--config", path, *extra, "--set", f"{key}={bad}"],
                          [key]))
    for path, (sub, rest) in rng.sample(sorted(CONFIGS.items()), 2):
        cases.append(Case(f"{path} unknown key", [sub, "--config", path, *rest_for(rest), "--set", "cem.sampels=3"],
                          ["cem.sampels"]))
    return cases


def path_cases(sandbox):
    """Paths that are files, FIFOs, directories, unwritable or missing."""
    d = lambda *p: os.path.join(sandbox, *p)  # noqa: E731
    os.makedirs(d("fix"))
    open(d("fix", "file"), "w").write("a file\n")
    os.mkfifo(d("fix", "fifo"))
    os.mkfifo(d("fix", "fifo.toml"))
    open(d("fix", "garbage.toml"), "wb").write(bytes(range(256)) * 4)
    open(d("fix", "syntax.toml"), "w").write("[synth\nseed = 1\n")
    os.makedirs(d("fix", "emptydir"))
    os.makedirs(d("fix", "fakedata"))
    open(d("fix", "fakedata", "traj_000000.h5"), "w").write("not hdf5")
    os.mkfifo(d("fix", "fakedata", "traj_000001.h5"))
    c = []
    for out in [d("fix", "file"), d("fix", "file", "sub"), d("fix", "fifo"), "/proc/vmpc_fuzz/out"]:
        c.append(Case(f"synth --out {os.path.basename(out)}", ["synth", "--trajectories", "1", "--out", out], [out],
                      out=False))
    for cfg in [d("fix", "emptydir"), d("fix", "fifo.toml"), d("fix", "garbage.toml"), d("fix", "syntax.toml"),
                d("fix", "n\u00f6ne.toml")]:
        c.append(Case(f"synth --config {os.path.basename(cfg)}", ["synth", "--config", cfg], [cfg]))
    c.append(Case("deploy --config fifo.toml", ["deploy", "--config", d("fix", "fifo.toml"), "--predictor", "sim",
                                                "--cost", "oracle", "--task-seed", "1"], [d("fix", "fifo.toml")]))
    for i, data in enumerate([d("fix", "file"), d("fix", "fifo"), d("fix", "emptydir"), d("fix", "missing"),
                              d("fix", "fakedata")]):
        sub = ("train-predictor", "train-registration")[i % 2]
        c.append(Case(f"{sub} --data {os.path.basename(data)}", [sub, "--data", data, "--steps", "1"], [data]))
    for pred in [d("fix", "file"), d("fix", "emptydir"), d("fix", "missing"), d("fix", "fifo")]:
        c.append(Case(f"deploy --predictor {os.path.basename(pred)}",
                      ["deploy", "--predictor", pred, "--cost", "oracle", "--task-seed", "1"], [pred]))
    for task in [d("fix", "emptydir"), d("fix", "fifo"), d("fix", "garbage.toml"), d("fix", "missing.toml")]:
        c.append(Case(f"deploy --task {os.path.basename(task)}",
                      ["deploy", "--predictor", "sim", "--cost", "oracle", "--task", task, "--dry-run"], [task]))
    return c


def task_cases(vmpc, sandbox, rng):
    """Mutations of a valid simulated task file."""
    tdir = os.path.join(sandbox, "task")
    r = subprocess.run([vmpc, "make-task", "--task-seed", "3", "--task-set", "short", "--out",
                        os.path.join(tdir, "base.toml"), "--log-level", "warn"], capture_output=True, text=True,
                       timeout=TIMEOUT_S)
    assert r.returncode == 0, f"make-task failed: {r.stdout}{r.stderr}"
    base = open(os.path.join(tdir, "base.toml")).read()
    open(os.path.join(tdir, "garbage.png"), "wb").write(b"\x89PNG garbage" * 10)
    open(os.path.join(tdir, "small.png"), "wb").write(png(10, 10))
    os.mkfifo(os.path.join(tdir, "fifo.png"))
    sim_at = base.index("[sim]")
    goal_png = "base_goal_front.png"

    def sub(a, b):
        assert a in base, a
        return base.replace(a, b, 1)

    mutants = {
        "no [sim]": (base[:sim_at], "has no [sim] table"),
        "points not pairs": (sub("goal_points = [[", "goal_points = [[1, 2, 3], ["), None),
        "points a string": (base.replace("goal_points = ", "goal_points = 'x' #", 1), None),
        "point outside": (sub("goal_points = [[", "goal_points = [[1000.0, -5.0], ["), None),
        "point nan": (sub("goal_points = [[", "goal_points = [[nan, 3.0], ["), None),
        "missing image": (sub(goal_png, "gone.png"), None),
        "garbage image": (sub(goal_png, "garbage.png"), None),
        "image too small": (sub(goal_png, "small.png"), None),
        "image a FIFO": (sub(goal_png, "fifo.png"), None),
        "image a directory": (sub(goal_png, "."), None),
        "other cameras": (sub('cameras = ["front"]', 'cameras = ["fr\u00f6nt"]'), None),
        "object out of range": (sub("object = ", "object = 99 #"), None),
        "negative scene seed": (sub("seed = ", "seed = -1 #"), None),
        "another scene": (sub("seed = ", "seed = 12345 #"), None),
        "start position short": (base.replace("start_position = [", "start_position = [0.1] #", 1), None),
        "quaternion not a quaternion": (base.replace("goal_quaternion = [", "goal_quaternion = [0, 0, 0, 0] #", 1),
                                        None),
        "syntax": (base.replace("[sim]", "[sim", 1), None),
        "empty": ("", None),
        "unknown key": (base + "\ncolour = 'red'\n", "colour"),
    }
    cases = []
    for i, (name, (text, needle)) in enumerate(mutants.items()):
        path = os.path.join(tdir, f"t{i:02d}.toml")
        open(path, "w").write(text)
        needles = [path] if needle is None else [needle]
        cases.append(Case(f"task: {name}", ["deploy", "--predictor", "sim", "--cost", "oracle", "--task", path,
                                             "--dry-run"], needles))
    return cases


def run_case(vmpc, case, case_dir, env):
    os.makedirs(case_dir)
    out = os.path.join(case_dir, "out")
    argv = [a.replace("{data}", env["VMPC_FUZZ_DATA"]) for a in case.argv]
    if case.out:
        argv += ["--out", out]
    before = sorted(os.listdir(case_dir))
    try:
        r = subprocess.run([vmpc, *argv], capture_output=True, env=env, timeout=TIMEOUT_S, stdin=subprocess.DEVNULL)
    except subprocess.TimeoutExpired:
        return [f"no answer in {TIMEOUT_S} s (a hang, or a bad value accepted)"]
    text = (r.stdout + r.stderr).decode("utf-8", "replace")
    problems = []
    if r.returncode < 0:
        problems.append(f"killed by signal {-r.returncode}")
    elif r.returncode != 1:
        problems.append(f"exit {r.returncode}, expected 1")
    if not any(n in text for n in case.needles):
        problems.append(f"the message names none of {case.needles}")
    for f in FORBIDDEN:
        if f in text:
            problems.append(f"output has '{f}'")
    if len(text) > MAX_OUTPUT:
        problems.append(f"{len(text)} characters of output")
    if case.out and os.path.lexists(out):
        problems.append(f"--out left behind: {sorted(os.listdir(out)) if os.path.isdir(out) else 'a file'}")
    after = sorted(x for x in os.listdir(case_dir) if x != "out")
    if after != before:
        problems.append(f"wrote outside --out: {sorted(set(after) - set(before))}")
    if problems:
        problems.append("output: " + text[-600:].replace("\n", "\n    "))
    return problems


def snapshot(root):
    """What a run could write beside the repository's files: the top level and configs/ (names and sizes)."""
    seen = {}
    for top in [root] + [os.path.join(root, "configs", d) for d in os.listdir(os.path.join(root, "configs"))]:
        if not os.path.isdir(top):
            continue
        for name in os.listdir(top):
            p = os.path.join(top, name)
            try:
                seen[p] = os.lstat(p).st_size if os.path.isfile(p) else -1
            except OSError:
                pass
    return seen


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("vmpc")
    ap.add_argument("--seed", type=int, default=20261224)
    ap.add_argument("--cases", type=int, default=30, help="--set cases drawn from every config key's mutations")
    ap.add_argument("-v", action="store_true", help="print every case")
    args = ap.parse_args()
    vmpc = os.path.abspath(args.vmpc)
    rng = random.Random(args.seed)
    sandbox = tempfile.mkdtemp(prefix="vmpc_fuzz_")
    repo_before = snapshot(os.getcwd())
    try:
        env = dict(os.environ, VMPC_THREADS="1", TMPDIR=sandbox, HOME=sandbox)
        data = os.path.join(sandbox, "data")
        subprocess.run([vmpc, "synth", "--out", data, "--trajectories", "2", "--log-level", "warn"], check=True,
                       env=env, timeout=TIMEOUT_S)
        env["VMPC_FUZZ_DATA"] = data
        cases = generate(rng, args.cases) + path_cases(sandbox) + task_cases(vmpc, sandbox, rng)
        failed = 0
        with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
            futures = [pool.submit(run_case, vmpc, c, os.path.join(sandbox, "cases", f"{i:03d}"), env)
                       for i, c in enumerate(cases)]
            for c, fut in zip(cases, futures):
                problems = fut.result()
                if problems:
                    failed += 1
                    print(f"FAIL: {c.name}\n  " + "\n  ".join(problems))
                elif args.v:
                    print(f"ok: {c.name}")
        written = sorted(set(snapshot(os.getcwd())) - set(repo_before))
        if written:
            failed += 1
            print(f"FAIL: files written into the repository: {written[:10]}")
        print(f"{len(cases) - failed} passed, {failed} failed ({len(cases)} cases, seed {args.seed})")
        return 1 if failed else 0
    finally:
        shutil.rmtree(sandbox, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
