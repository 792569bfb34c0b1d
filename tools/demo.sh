#!/usr/bin/env bash
# The main job, from an empty machine: install, build (Release), and run the
# pushing benchmark in simulation with the models shipped in models/sim_push/
# (the registration and oracle costs and do-nothing on 10 seeded short tasks,
# the README's table; --full: all four costs on 10 long + 10 short tasks) next
# to the simulator as the model (the upper bound, oracle cost), then print the
# tables.
# With --from-scratch the whole chain instead: collect experience, train the
# video predictor and the registration network on it, then the benchmark.
# Each stage is skipped when its output exists (the benchmark resumes episode
# by episode), so a second run only redoes what is missing.
#
#   tools/demo.sh                       # shipped models (CPU): 10 short tasks, registration + oracle + do-nothing,
#                                       # 45 steps, CEM 200/100/100, two episodes at a time (~15 min after the
#                                       # build on 2 cores); the upper bound on the first 3 of the tasks
#   tools/demo.sh --full                # every cost (+ propagation, tracker) on 10 long + 10 short tasks, the
#                                       # upper bound on all 20 (~3 h on 2 cores)
#   tools/demo.sh --from-scratch        # collect -> train both -> benchmark: 1,000 trajectories, 2,000 + 3,000 steps
#   tools/demo.sh --from-scratch --quick  # toy scale (120 trajectories, 150 + 300 steps, 1 task per set of 15
#                                       # steps), a few minutes after the build
#   tools/demo.sh --from-scratch --profile paper   # paper-size models and sim_push.toml (25 + 25 tasks, 120
#                                       # steps, CEM 400/200/200), for a machine with a GPU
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
scratch=0
full=0
while (($#)); do
  case "$1" in
    --quick) quick=1 ;;
    --full) full=1 ;;
    --from-scratch) scratch=1 ;;
    --profile) profile=$2; shift ;;
    *) echo "demo.sh: unknown argument $1 (use --full, --from-scratch, --quick or --profile small|paper)" >&2; exit 2 ;;
  esac
  shift
done
case "$profile" in small|paper) ;; *) echo "demo.sh: --profile must be small or paper" >&2; exit 2 ;; esac
if ((!scratch)) && { ((quick)) || [[ $profile != small ]]; }; then
  echo "demo.sh: --quick and --profile choose the training of --from-scratch; the shipped models need neither" >&2
  exit 2
fi

if ((quick && full)); then echo "demo.sh: --quick and --full contradict each other; pick one" >&2; exit 2; fi

# The README's table: 10 short tasks, an episode ends once the estimate stays
# under the threshold in 3 frames in a row, one intra-op thread per episode and two
# episodes side by side (the results do not depend on the number of workers)
bench_config=configs/benchmark/sim_push_cpu.toml
common=(--workers "$jobs" --threads 1 --set deploy.early_stop_steps=3 --set deploy.write_frames=false)
bench_args=(--tasks 10 "${common[@]}" --costs registration,oracle,do-nothing --set 'benchmark.task_sets=["short"]')
upper_args=(--tasks 3 "${common[@]}" --set 'benchmark.task_sets=["short"]')
suffix=""
if ((full)); then
  bench_args=(--tasks 10 "${common[@]}") upper_args=(--tasks 10 "${common[@]}") suffix=_full
fi
if ((quick)); then
  bench_args=(--tasks 1 --steps 15 --set 'cem.samples=[60,30,30]' --set deploy.plan_previews=1)
  upper_args=("${bench_args[@]}")
fi
device=cpu
if [[ $profile == paper ]]; then  # sim_push.toml as it is: 25 + 25 tasks, every cost
  device=cuda bench_config=configs/benchmark/sim_push.toml bench_args=() upper_args=()
fi

step() { echo; echo "=== [demo] $* ==="; }

step "setup"
tools/setup.sh
step "build (Release)"
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j "$jobs" --target vmpc
vmpc=build/bin/vmpc

if ((scratch)); then
  trajectories=1000 pred_steps=2000 reg_steps=3000
  if ((quick)); then trajectories=120 pred_steps=150 reg_steps=300; fi
  data="$demo_dir/data/push"
  step "collect $trajectories simulated trajectories into $data (configs/collect/sim_push.toml, resumable)"
  $vmpc collect --config configs/collect/sim_push.toml --out "$data" --trajectories "$trajectories"
  $vmpc inspect "$data" --sheet "$demo_dir/push_sheet.png"

  pred_config=configs/train/predictor_sim_push.toml reg_config=configs/train/registration_sim_push.toml
  if [[ $profile == paper ]]; then
    pred_config=configs/train/predictor_paper.toml reg_config=configs/train/registration_paper.toml
  fi
  pred="$demo_dir/runs/predictor_$profile"
  if [[ -f $pred/model.pt && -f $pred/checkpoint.pt ]]; then
    step "video predictor: $pred exists, skipped"
  else
    step "train the video predictor ($pred_config, $pred_steps steps) into $pred"
    resume=(); [[ -f $pred/checkpoint.pt ]] && resume=(--resume)
    $vmpc train-predictor --config "$pred_config" --data "$data" --out "$pred" \
      --steps "$pred_steps" --device "$device" "${resume[@]}"
  fi
  /usr/bin/python3 tools/plot_metrics.py "$pred/metrics.csv" -o "$pred/metrics.png"

  reg="$demo_dir/runs/registration_$profile"
  if [[ -f $reg/model.pt && -f $reg/checkpoint.pt ]]; then
    step "registration: $reg exists, skipped"
  else
    step "train the registration network ($reg_config, $reg_steps steps) into $reg"
    resume=(); [[ -f $reg/checkpoint.pt ]] && resume=(--resume)
    $vmpc train-registration --config "$reg_config" --data "$data" --out "$reg" \
      --steps "$reg_steps" --device "$device" --set curriculum.ramp_steps=$((reg_steps / 3 + 1)) "${resume[@]}"
  fi
  /usr/bin/python3 tools/plot_metrics.py "$reg/metrics.csv" -o "$reg/metrics.png"
  bench="$demo_dir/benchmark_$profile$suffix"
else
  pred=models/sim_push/predictor reg=models/sim_push/registration
  for m in "$pred" "$reg"; do
    [[ -f $m/model.pt ]] || { echo "demo.sh: $m/model.pt is missing; is this a full clone? (or use --from-scratch)" >&2; exit 1; }
  done
  step "shipped models: $pred ($(grep -m1 -o 'steps so far: \*\*[0-9,]*' "$pred/MODEL.md" | tr -d '*' || true)), $reg"
  bench="$demo_dir/benchmark_shipped$suffix"
fi

step "benchmark: the shipped or trained models on seeded pushing tasks ($bench_config ${bench_args[*]}) into $bench (resumable)"
$vmpc benchmark --config "$bench_config" --predictor "$pred" --registration "$reg" --out "$bench" \
  --device "$device" ${bench_args[@]+"${bench_args[@]}"}
upper="$demo_dir/benchmark_upper_bound$suffix"
step "the upper bound: the simulator as the model, oracle cost, into $upper (resumable)"
$vmpc benchmark --config "$bench_config" --predictor sim --costs oracle --out "$upper" \
  ${upper_args[@]+"${upper_args[@]}"}

step "results"
echo "predictor:    $pred (MODEL.md, metrics.csv)"
echo "registration: $reg (MODEL.md, metrics.csv)"
echo "benchmark:    $bench (summary.md, curves.png, episodes.csv; one deploy folder per episode in episodes/)"
echo
cat "$bench/summary.md"
echo
echo "The upper bound (--predictor sim):"
cat "$upper/summary.md"
