#!/usr/bin/env bash
# Data-parallel training throughput on this machine: `vmpc train-predictor`
# (configs/train/predictor_small.toml) with 1 process and with 2 ranks
# (c10d Gloo over a file store), samples/s and the share of the step spent in
# collectives.  Prints a table.
#
#   tools/bench/ddp_bench.sh [DATA_DIR] [STEPS]     (default: 64 synthetic trajectories, 30 steps)
set -euo pipefail
cd "$(dirname "$0")/../.."
vmpc=build/bin/vmpc
steps=${2:-30}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
data=${1:-}
if [[ -z $data ]]; then
  data=$work/data
  $vmpc synth --out "$data" --trajectories 64 --cameras 2 --log-level warn >/dev/null
fi
batch=$(grep -E '^batch_size' configs/train/predictor_small.toml | head -1 | sed 's/[^0-9]*\([0-9]*\).*/\1/')
common=(--data "$data" --steps "$steps" --set train.eval_every=100000 --set train.checkpoint_every=100000
        --set train.val_batches=1 --set train.strip_samples=1 --set train.log_every=5 --log-level info)
rate() { grep -oE 'at [0-9.]+ steps/s' "$1" | tail -1 | grep -oE '[0-9.]+'; }
cores=$(nproc)

$vmpc train-predictor "${common[@]}" --out "$work/one" --threads "$cores" >"$work/one.log" 2>&1
one=$(rate "$work/one.log")

per=$((cores / 2 > 0 ? cores / 2 : 1))
RANK=1 WORLD_SIZE=2 $vmpc train-predictor "${common[@]}" --out "$work/two" --threads "$per" \
  --set "distributed.file_store=$work/store" >"$work/r1.log" 2>&1 &
pid=$!
RANK=0 WORLD_SIZE=2 $vmpc train-predictor "${common[@]}" --out "$work/two" --threads "$per" \
  --set "distributed.file_store=$work/store" >"$work/r0.log" 2>&1
wait $pid
two=$(rate "$work/r0.log")
comm=$(grep -oE '[0-9.]+ s in collectives' "$work/r0.log" | grep -oE '^[0-9.]+')

echo "predictor_small, batch $batch per process, $steps steps, $cores cores"
echo
echo "| processes | threads each | steps/s | samples/s | collectives share of the run |"
echo "|---:|---:|---:|---:|---:|"
awk -v r="$one" -v b="$batch" -v c="$cores" 'BEGIN { printf "| 1 | %d | %.2f | %.1f | - |\n", c, r, r * b }'
awk -v r="$two" -v b="$batch" -v p="$per" -v comm="$comm" -v s="$steps" \
  'BEGIN { printf "| 2 | %d | %.2f | %.1f | %.0f %% |\n", p, r, 2 * r * b, 100 * comm / (s / r) }'
