#!/usr/bin/env bash
# Usage: collect_test.sh path/to/vmpc.  `vmpc collect` as a user runs it.
source "$(dirname "$0")/lib.sh"
small=(--set explore.macro_actions=2 --set render.native_height=48 --set render.native_width=64 --log-level warn)

out=$("$vmpc" collect --out "$tmp/d" --trajectories 3 --workers 2 "${small[@]}" 2>&1)
check "collect exit 0" test $? -eq 0
check "collect summary" contains "$out" "3 written, 0 kept"
check "collect config" test -f "$tmp/d/config.toml"
out=$("$vmpc" inspect "$tmp/d" 2>&1)
check "inspect validates" contains "$out" "3 valid, 0 invalid"
check "inspect steps" contains "$out" "6 actions per trajectory"
check "inspect object motion" contains "$out" "of object-steps move more than 0.5 px (front camera); "
out=$("$vmpc" collect --out "$tmp/d" --trajectories 4 "${small[@]}" 2>&1)
check "resume" contains "$out" "1 written, 3 kept"
out=$("$vmpc" collect --out "$tmp/d" --trajectories 4 --seed 9 "${small[@]}" 2>&1); rc=$?
check "other config refused" test $rc -eq 1
check "other config message" contains "$out" "was collected with another config"
check "saved config kept" grep -q "seed = 0" "$tmp/d/config.toml"

# a run folder records the scene its data were collected in; deploy refuses another before anything runs
"$vmpc" train-predictor --data "$tmp/d" --out "$tmp/p" --steps 1 --set 'model.encoder_widths=[4,4,4]' \
  --set 'model.decoder_widths=[4,4]' --set train.horizon=3 --set train.batch_size=2 --set train.val_batches=1 \
  --set train.strip_samples=1 --set train.loader_threads=0 --log-level warn >/dev/null
check "the run records its data's scene" grep -q "^sim.objects.count = 2$" "$tmp/p/scene.toml"
scene=(--set 'sim.cameras=["front","side"]' --set sim.objects.count=2 --set sim.objects.width=0.025
       --set sim.finger_open=0 --set render.native_height=48 --set render.native_width=64)
out=$("$vmpc" deploy --predictor "$tmp/p" --cost oracle --task-seed 1 --out "$tmp/x" --dry-run "${scene[@]}" \
  --set 'cem.samples=[20]' --log-level warn 2>&1)
check "the data's scene: deploy runs" test $? -eq 0
out=$("$vmpc" deploy --predictor "$tmp/p" --cost oracle --task-seed 1 --out "$tmp/y" --dry-run "${scene[@]}" \
  --set sim.objects.width=0.04 2>&1); rc=$?
check "another scene: exit 1" test $rc -eq 1
check "another scene: the key and both values" contains "$out" "predictor run $tmp/p was trained on data collected in \
another scene: sim.objects.width is 0.025 there ($tmp/p/scene.toml) but 0.04 in \
configs/deploy/sim.toml"
check "another scene: nothing written" test ! -e "$tmp/y"

out=$("$vmpc" collect --out "$tmp/e" --set 'sim.cameras=["front","top"]' 2>&1)
check "unknown camera" contains "$out" "unknown camera name 'top' in sim.cameras; define sim.camera.top.position and sim.camera.top.lookat, or use one of: front, side"
out=$("$vmpc" collect --out "$tmp/e" --set sim.objects.count=0 2>&1)
check "zero objects" contains "$out" "scene.objects.count must be in [1, 8], got 0"
out=$("$vmpc" collect --out "$tmp/e" --set explore.sigma_xy=-1 2>&1)
check "negative sigma" contains "$out" "explore.sigma_xy must be >= 0, got -1"
out=$("$vmpc" collect --out "$tmp/e" --set explore.aim_at_object=2 2>&1)
check "aim probability" contains "$out" "explore.aim_at_object must be a probability (0 to 1), got 2"
out=$("$vmpc" collect --out "$tmp/e" --set sim.objects.colour=1 2>&1)
check "unknown key" contains "$out" "unknown key 'sim.objects.colour'; valid keys in [sim.objects] are:"
out=$("$vmpc" collect --out "$tmp/e" --robot sawyer 2>&1); rc=$?
# without ROS the build says how to get the backend; with it, that the sim config is not a Sawyer config
check "sawyer refused, saying why" grep -qE "built without the Sawyer backend; rebuild with ROS|describes the simulation \(\[sim\]\); --robot sawyer needs a Sawyer config" <<<"$out"
check "sawyer exit 1" test $rc -eq 1
out=$("$vmpc" collect --out "$tmp/e" --shard 3/2 2>&1)
check "bad shard" contains "$out" "--shard '3/2' must be i/n with 0 <= i < n"

finish
