#!/usr/bin/env bash
# The main job end to end, from an empty machine: install, build (Release),
# then run the pipeline.  Each stage is skipped when its output exists, so a
# second run only redoes what is missing.
#
#   tools/demo.sh            # small settings
#   DEMO_DIR=/tmp/demo tools/demo.sh
#
# Today the pipeline is: a synthetic dataset -> `vmpc inspect` with a contact
# sheet.  collect -> train-predictor -> train-registration -> benchmark join
# as their stages land.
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

step "dataset: $demo_dir/data/synth"
$vmpc synth --out "$demo_dir/data/synth" --trajectories 32 --cameras 2 --seed 0

step "inspect"
$vmpc inspect "$demo_dir/data/synth" --sheet "$demo_dir/synth_sheet.png" --mark-objects

echo
echo "[demo] done: contact sheet at $demo_dir/synth_sheet.png"
