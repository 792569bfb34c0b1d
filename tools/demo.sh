#!/usr/bin/env bash
# The main job end to end, from an empty machine: install, build (Release),
# then run the pipeline.  Each stage is skipped when its output exists, so a
# second run only redoes what is missing.
#
#   tools/demo.sh            # small settings
#   DEMO_DIR=/tmp/demo tools/demo.sh
#
# Today the pipeline is: `vmpc collect` in the MuJoCo simulation ->
# `vmpc inspect` with a contact sheet.  train-predictor -> train-registration
# -> benchmark join as their stages land.
set -euo pipefail
cd "$(dirname "$0")/.."
demo_dir=${DEMO_DIR:-demo}
jobs=${JOBS:-$(nproc)}

step() { echo; echo "=== [demo] $* ==="; }

step "setup"
tools/setup.sh
step "build (Release)"
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j "$jobs" --target vmpc
vmpc=build/bin/vmpc

trajectories=${DEMO_TRAJECTORIES:-400}
step "collect $trajectories simulated trajectories into $demo_dir/data/push (resumable)"
$vmpc collect --config configs/collect/sim.toml --out "$demo_dir/data/push" --trajectories "$trajectories"

step "inspect"
$vmpc inspect "$demo_dir/data/push" --sheet "$demo_dir/push_sheet.png"

echo
echo "[demo] done: dataset in $demo_dir/data/push, contact sheet at $demo_dir/push_sheet.png"
