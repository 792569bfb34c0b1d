#!/usr/bin/env bash
# The main job end to end, from an empty machine: install, build (Release),
# collect experience in the MuJoCo simulation, train the video predictor and
# the registration network on it, then run the pushing benchmark with all
# four costs (registration, propagation, tracker, oracle) and print the
# table.  Each stage is skipped when its output exists (the benchmark resumes
# episode by episode), so a second run only redoes what is missing.
#
#   tools/demo.sh                 # small settings (CPU)
#   tools/demo.sh --quick         # toy scale, about 4 minutes after the build
#   tools/demo.sh --profile paper # the paper-size models, for a machine with a GPU
#   DEMO_DIR=/tmp/demo tools/demo.sh
#
set -euo pipefail
cd "$(dirname "$0")/.."
# ccache: paths relative to the checkout, so clones in other folders share the cache
export CCACHE_BASEDIR="$PWD"
demo_dir=${DEMO_DIR:-demo}
jobs=${JOBS:-$(nproc)}
profile=small
quick=0
while (($#)); do
  case "$1" in
    --quick) quick=1 ;;
    --profile) profile=$2; shift ;;
    *) echo "demo.sh: unknown argument $1 (use --quick or --profile small|paper)" >&2; exit 2 ;;
  esac
  shift
done
case "$profile" in small|paper) ;; *) echo "demo.sh: --profile must be small or paper" >&2; exit 2 ;; esac

trajectories=1000 pred_steps=2000 reg_steps=3000
bench_config=configs/benchmark/sim_push_cpu.toml bench_args=()
if ((quick)); then
  trajectories=120 pred_steps=150 reg_steps=300
  bench_args=(--tasks 1 --steps 15 --set 'cem.samples=[60,30,30]' --set deploy.plan_previews=1)
fi
device=cpu
if [[ $profile == paper ]]; then device=cuda; bench_config=configs/benchmark/sim_push.toml; fi

step() { echo; echo "=== [demo] $* ==="; }

step "setup"
tools/setup.sh
step "build (Release)"
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j "$jobs" --target vmpc
vmpc=build/bin/vmpc
data="$demo_dir/data/push"

step "collect $trajectories simulated trajectories into $data (resumable)"
$vmpc collect --config configs/collect/sim.toml --out "$data" --trajectories "$trajectories"
$vmpc inspect "$data" --sheet "$demo_dir/push_sheet.png"

pred="$demo_dir/runs/predictor_$profile"
if [[ -f $pred/model.pt && -f $pred/checkpoint.pt ]]; then
  step "video predictor: $pred exists, skipped"
else
  step "train the video predictor ($profile, $pred_steps steps) into $pred"
  resume=(); [[ -f $pred/checkpoint.pt ]] && resume=(--resume)
  $vmpc train-predictor --config "configs/train/predictor_$profile.toml" --data "$data" --out "$pred" \
    --steps "$pred_steps" --device "$device" "${resume[@]}"
fi
/usr/bin/python3 tools/plot_metrics.py "$pred/metrics.csv" -o "$pred/metrics.png"

reg="$demo_dir/runs/registration_$profile"
if [[ -f $reg/model.pt && -f $reg/checkpoint.pt ]]; then
  step "registration: $reg exists, skipped"
else
  step "train the registration network ($profile, $reg_steps steps) into $reg"
  resume=(); [[ -f $reg/checkpoint.pt ]] && resume=(--resume)
  $vmpc train-registration --config "configs/train/registration_$profile.toml" --data "$data" --out "$reg" \
    --steps "$reg_steps" --device "$device" --set curriculum.ramp_steps=$((reg_steps / 3 + 1)) "${resume[@]}"
fi
/usr/bin/python3 tools/plot_metrics.py "$reg/metrics.csv" -o "$reg/metrics.png"

bench="$demo_dir/benchmark_$profile"
step "benchmark: every cost on seeded pushing tasks ($bench_config) into $bench (resumable)"
$vmpc benchmark --config "$bench_config" --predictor "$pred" --registration "$reg" --out "$bench" \
  --device "$device" "${bench_args[@]}"

step "results"
echo "dataset:      $data ($demo_dir/push_sheet.png)"
echo "predictor:    $pred (strip.png, validation.mp4, metrics.png)"
echo "registration: $reg (warped.png, metrics.png)"
grep -E ",val,(psnr|copy_last_psnr)," "$pred/metrics.csv" | tail -2
grep -E ",val,(zero_flow_)?track_err_h08," "$reg/metrics.csv" | tail -2 || true
echo "benchmark:    $bench (summary.md, curves.png, episodes.csv; one deploy folder per episode in episodes/)"
echo
cat "$bench/summary.md"
