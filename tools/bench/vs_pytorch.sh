#!/usr/bin/env bash
# vmpc's predictor against the same model in PyTorch (issue "Throughput"), side
# by side in one run: checks that tools/bench/pytorch_twin.py gives vmpc's
# outputs and gradients within 1e-5, then times, alternately for --rounds
# rounds, vmpc (build/bin/bench_vs_pytorch), PyTorch eager and PyTorch
# TorchScript (traced and frozen for planning, traced for training) on
#   plan400, plan200  the planner's calls (one camera, horizon 15, one distribution, no masks or frames returned)
#   train16           one training step (batch 16, 2 + 15 frames, forward + backward + Adam)
# and prints one table (median and min–max of the rounds, each the best of
# --repeats calls), the ratios of the medians, and each workload's floor: its
# multiply-adds at the machine's float32 GEMM rate on the same threads
# (2 flops a MAC for planning, 6 for a training step: forward and two backward
# products), with the share of it vmpc reaches.
#
#   tools/bench/vs_pytorch.sh                                  # models/sim_push/predictor, 2 threads, 5 rounds
#   tools/bench/vs_pytorch.sh --run DIR --rounds 3 --threads 1
#   tools/bench/vs_pytorch.sh --config configs/train/predictor_small.toml --cameras 2   # a config's model, random weights
#   tools/bench/vs_pytorch.sh --baseline /tmp/bench_vs_pytorch_old   # an older build as a 4th column
#
# plan<S> is S samples of every camera (S x V sequences), train<B> B trajectories.
#
# Same allocator settings in both (vmpc's SetUpProcess: mmap off, trim 1 GiB,
# top pad 256 MiB), and OpenBLAS (the GEMM) held to --threads. Needs python3-torch (apt install python3-torch) and a built
# build/bin/bench_vs_pytorch. Pause other work on the machine while it runs.
set -euo pipefail
cd "$(dirname "$0")/../.."

run=models/sim_push/predictor
config=""
cameras=1
rounds=5
threads=2
repeats=5
vmpc=${VMPC_BENCH_BIN:-build/bin/bench_vs_pytorch}
baseline=""
workloads=plan400,plan200,train16
while (($#)); do
  case "$1" in
    --run) run=$2; shift ;;
    --config) config=$2; shift ;;
    --cameras) cameras=$2; shift ;;
    --rounds) rounds=$2; shift ;;
    --threads) threads=$2; shift ;;
    --repeats) repeats=$2; shift ;;
    --baseline) baseline=$2; shift ;;
    --workloads) workloads=$2; shift ;;
    -h|--help) sed -n '2,24p' "$0"; exit 0 ;;
    *) echo "vs_pytorch.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done
[[ -x $vmpc ]] || { echo "vs_pytorch.sh: $vmpc not found; build it: cmake --build build --target bench_vs_pytorch" >&2; exit 1; }
[[ -z $baseline || -x $baseline ]] || { echo "vs_pytorch.sh: --baseline $baseline is not an executable" >&2; exit 1; }
export MALLOC_MMAP_MAX_=0 MALLOC_TRIM_THRESHOLD_=1073741824 MALLOC_TOP_PAD_=268435456 OPENBLAS_NUM_THREADS=$threads
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
if [[ -n $config ]]; then
  "$vmpc" --make-run "$tmp/run" --config "$config" --cameras "$cameras" || exit 1
  run=$tmp/run
fi
[[ -f $run/model.pt && -f $run/predictor.toml ]] || { echo "vs_pytorch.sh: --run $run is not a predictor run folder (model.pt, predictor.toml)" >&2; exit 1; }
py=/usr/bin/python3
"$py" -c 'import torch' 2>/dev/null || { echo "vs_pytorch.sh: $py has no torch; install it: apt install python3-torch" >&2; exit 1; }
[[ $rounds =~ ^[1-9][0-9]*$ ]] || { echo "vs_pytorch.sh: --rounds must be a positive integer" >&2; exit 2; }


echo "== equal outputs: ${config:-$run}"
"$vmpc" --run "$run" --export "$tmp/check.pt" --threads "$threads" >/dev/null
if ! "$py" tools/bench/pytorch_twin.py --run "$run" --check "$tmp/check.pt" --threads "$threads" >"$tmp/check.txt"; then
  cat "$tmp/check.txt"
  echo "vs_pytorch.sh: the twin's outputs differ from vmpc's; timings would compare different models" >&2
  exit 1
fi
tail -1 "$tmp/check.txt"

echo "== timing: $rounds rounds, $threads threads, best of $repeats calls each"
for ((r = 1; r <= rounds; ++r)); do
  "$vmpc" --run "$run" --time "gemm2048,$workloads" --threads "$threads" --repeats "$repeats" | sed 's/^/vmpc /' >>"$tmp/times"
  "$py" tools/bench/pytorch_twin.py --run "$run" --time "$workloads" --mode eager --threads "$threads" --repeats "$repeats" | sed 's/^/eager /' >>"$tmp/times"
  "$py" tools/bench/pytorch_twin.py --run "$run" --time "$workloads" --mode script --threads "$threads" --repeats "$repeats" | sed 's/^/script /' >>"$tmp/times"
  if [[ -n $baseline ]]; then
    "$baseline" --run "$run" --time "$workloads" --threads "$threads" --repeats "$repeats" | sed 's/^/baseline /' >>"$tmp/times"
  fi
  echo "  round $r done"
done

cameras=$(sed -n 's/^num_cameras = //p' "$run/predictor.toml")
"$py" - "$tmp/times" "$workloads" "$threads" "$baseline" "$cameras" <<'EOF'
import statistics, sys
from collections import defaultdict
times = defaultdict(list)
macs = None
for line in open(sys.argv[1]):
    who, what, secs = line.split()
    if what == "macs":
        macs = float(secs)
        continue
    times[(who, what)].append(float(secs))
workloads, threads, baseline, cameras = sys.argv[2].split(","), sys.argv[3], sys.argv[4], int(sys.argv[5])
cols = ["vmpc", "eager", "script"] + (["baseline"] if baseline else [])
def rate(what, s):  # rollouts/s or steps/s
    return (int(what[4:]) if what.startswith("plan") else 1) / s
def cell(who, what):
    r = sorted(rate(what, s) for s in times[(who, what)])
    d = 1 if what.startswith("plan") else 2
    return f"{statistics.median(r):.{d}f} ({r[0]:.{d}f}–{r[-1]:.{d}f})", statistics.median(r)
g = sorted(2 * 2048**3 / s / 1e9 for s in times[("vmpc", "gemm2048")])
gemm = statistics.median(g)
print(f"\nfloat32 GEMM 2048^3 on {threads} threads: {gemm:.0f} GFLOP/s (median of {len(g)}); "
      f"the model: {macs / 1e6:.2f} MMAC a predicted frame, {cameras} camera(s)\n")
names = {"vmpc": "vmpc", "eager": "PyTorch eager", "script": "TorchScript", "baseline": f"baseline ({baseline})"}
print("| workload | unit | " + " | ".join(names[c] for c in cols) +
      " | vmpc / eager | vmpc / TorchScript | floor | vmpc's share of the floor |")
print("|---|---|" + "---:|" * (len(cols) + 4))
for w in workloads:
    cells = {c: cell(c, w) for c in cols}
    plan = w.startswith("plan")
    unit = "rollouts/s" if plan else "steps/s"
    n = int(w[4:] if plan else w[5:])
    # the floor: every multiply-add of the call at the GEMM rate
    floor_s = n * cameras * 15 * macs * (2 if plan else 6) / (gemm * 1e9)
    floor_rate = (n if plan else 1) / floor_s
    d = 1 if plan else 2
    print(f"| {w} | {unit} | " + " | ".join(cells[c][0] for c in cols) +
          f" | {cells['vmpc'][1] / cells['eager'][1]:.2f}x | {cells['vmpc'][1] / cells['script'][1]:.2f}x"
          f" | {floor_rate:.{d}f} | {100 * cells['vmpc'][1] / floor_rate:.0f} % |")
if "plan400" in workloads:
    s = statistics.median(times[("vmpc", "plan400")])
    print(f"\nCEM replan, 800 samples x 15 steps of {cameras} camera(s) (2 x plan400, vmpc): {2 * s:.2f} s")
print("\n(median (min–max) of the rounds; each round's figure is the best of its calls)")
EOF
