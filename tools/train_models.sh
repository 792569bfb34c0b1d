#!/usr/bin/env bash
# The training campaign of the shipped models (models/sim_push/): re-creates the
# training data if it is missing, resumes both trainers from models/ (or starts
# them from their configs), trains for a fixed wall-clock budget, evaluates, and
# writes the run folders back into models/ atomically.  Meant to run in the
# background for most of a working day; commit models/ afterwards.
#
#   tools/train_models.sh --minutes 120                  # both trainers side by side, one core each
#   tools/train_models.sh --minutes 90 --only predictor
#   tools/train_models.sh --minutes 60 --registration-minutes 30
#   VMPC_DATA=/data/sim_push VMPC_RUNS=/scratch/runs tools/train_models.sh --minutes 10
#   VMPC_MODELS=/tmp/m tools/train_models.sh --minutes 1 --trajectories 40   # a smoke run on less data
#
# Pausing is safe (kill -STOP / -CONT on the trainers); Ctrl-C or SIGTERM makes
# each trainer checkpoint and exit, and what finished is still copied back.
# The data set (configs/collect/sim_push.toml, seed in the config) is the same
# bytes on every machine; a directory collected with another config is refused.
set -euo pipefail
cd "$(dirname "$0")/.."

minutes=""
reg_minutes=""
only=all
threads=1
trajectories=()
while (($#)); do
  case "$1" in
    --minutes) minutes=$2; shift ;;
    --registration-minutes) reg_minutes=$2; shift ;;
    --only) only=$2; shift ;;
    --threads) threads=$2; shift ;;
    --trajectories) trajectories=(--trajectories "$2"); shift ;;
    -h|--help) sed -n '2,19p' "$0"; exit 0 ;;
    *) echo "train_models.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done
[[ $minutes =~ ^[0-9]+([.][0-9]+)?$ ]] || { echo "train_models.sh: --minutes N is required (a number of minutes)" >&2; exit 2; }
reg_minutes=${reg_minutes:-$minutes}
[[ $reg_minutes =~ ^[0-9]+([.][0-9]+)?$ ]] || { echo "train_models.sh: --registration-minutes must be a number" >&2; exit 2; }
case "$only" in all|predictor|registration) ;; *) echo "train_models.sh: --only must be predictor or registration" >&2; exit 2 ;; esac

vmpc=${VMPC_BIN:-build/bin/vmpc}
[[ -x $vmpc ]] || { echo "train_models.sh: $vmpc not found; build first (tools/test.sh or cmake --build build --target vmpc)" >&2; exit 1; }
models=${VMPC_MODELS:-models/sim_push}
data=${VMPC_DATA:-/tmp/vmpc_data/sim_push}
runs=${VMPC_RUNS:-/tmp/vmpc_runs/sim_push}
mkdir -p "$models" "$runs"

log() { echo "[train_models $(date +%H:%M:%S)] $*"; }

# 1. the data: collect resumes a partial directory and refuses another config's
log "data: $data (configs/collect/sim_push.toml)"
"$vmpc" collect --config configs/collect/sim_push.toml --out "$data" ${trajectories[@]+"${trajectories[@]}"}

# 2. a run folder per model: from models/ when it holds one, else fresh
prepare() {  # name -> prints the flags that resume or start it
  local name=$1 run=$runs/$1
  if [[ -f $models/$name/checkpoint.pt ]]; then
    if [[ ! -f $run/checkpoint.pt ]] || ! cmp -s "$models/$name/checkpoint.pt" "$run/checkpoint.pt"; then
      rm -rf "$run"
      mkdir -p "$run"
      cp -a "$models/$name/." "$run/"
    fi
    echo "--resume"
  elif [[ -f $run/checkpoint.pt ]]; then
    echo "--resume"  # a run of this machine that was never copied back
  fi
}

# 3. copy a run folder back: the files deploy loads, the training state and
# the figures, never the per-step sample images; swapped in by rename
publish() {
  local name=$1 run=$runs/$1 tmp=$models/.$1.tmp old=$models/.$1.old
  [[ -f $run/checkpoint.pt && -f $run/model.pt ]] || { log "$name: no checkpoint in $run, nothing to copy"; return 1; }

  rm -rf "$tmp" "$old"
  mkdir -p "$tmp"
  local f
  for f in model.pt checkpoint.pt config.toml metrics.csv predictor.toml registration.toml; do
    [[ -f $run/$f ]] && cp "$run/$f" "$tmp/"
  done
  [[ -f $models/$name/MODEL.md ]] && cp "$models/$name/MODEL.md" "$tmp/"
  sync
  [[ -d $models/$name ]] && mv "$models/$name" "$old"
  mv "$tmp" "$models/$name"
  rm -rf "$old"
  log "$name: $(du -sb "$models/$name" | cut -f1) bytes in $models/$name"
}

pids=()
names=()
trap 'for p in "${pids[@]}"; do kill -INT "$p" 2>/dev/null || true; done' INT TERM

if [[ $only != registration ]]; then
  resume=$(prepare predictor)
  log "predictor: $runs/predictor ${resume:-(fresh)} for $minutes min"
  "$vmpc" train-predictor --config configs/train/predictor_sim_push.toml --data "$data" --out "$runs/predictor" \
    --threads "$threads" --max-minutes "$minutes" $resume >"$runs/predictor.log" 2>&1 &
  pids+=($!) names+=(predictor)
fi
if [[ $only != predictor ]]; then
  resume=$(prepare registration)
  log "registration: $runs/registration ${resume:-(fresh)} for $reg_minutes min"
  "$vmpc" train-registration --config configs/train/registration_sim_push.toml --data "$data" \
    --out "$runs/registration" --threads "$threads" --max-minutes "$reg_minutes" $resume \
    >"$runs/registration.log" 2>&1 &
  pids+=($!) names+=(registration)
fi
log "trainer pids: ${pids[*]} (logs in $runs/*.log)"

status=0
for i in "${!pids[@]}"; do
  rc=0
  wait "${pids[$i]}" || rc=$?
  # 0 done or out of time, 130 interrupted: both checkpointed and exported
  if ((rc == 0 || rc == 130)); then
    tail -n 1 "$runs/${names[$i]}.log"
    publish "${names[$i]}" || status=1
  else
    log "${names[$i]} failed (exit $rc); models/ left as it was; see $runs/${names[$i]}.log"
    tail -n 5 "$runs/${names[$i]}.log" >&2
    status=1
  fi
done
exit $status
