#!/usr/bin/env bash
# Usage: train_test.sh path/to/vmpc.  The trainers' command lines, end to end, at toy size.
source "$(dirname "$0")/lib.sh"

"$vmpc" synth --out "$tmp/d" --trajectories 6 --cameras 2 --set synth.image_height=24 --set synth.image_width=32 \
  --log-level warn >/dev/null
tiny=(--set 'model.encoder_widths=[4,4,4]' --set 'model.decoder_widths=[4,4]' --set train.horizon=3
      --set train.batch_size=2 --set train.val_batches=1 --set train.strip_samples=1 --set train.loader_threads=0
      --log-level warn)
out=$("$vmpc" train-predictor --data "$tmp/d" --out "$tmp/p" --steps 3 "${tiny[@]}" 2>&1)
check "predictor exit 0" test $? -eq 0
check "predictor summary" contains "$out" "steps 0 -> 3"
for f in model.pt predictor.toml checkpoint.pt metrics.csv strip.png validation.mp4 config.toml; do
  check "predictor run has $f" test -s "$tmp/p/$f"
done
check "metrics has psnr" grep -q ",val,psnr," "$tmp/p/metrics.csv"
check "metrics has baseline" grep -q ",val,copy_last_psnr," "$tmp/p/metrics.csv"
out=$("$vmpc" train-predictor --data "$tmp/d" --out "$tmp/p" --steps 5 "${tiny[@]}" 2>&1); rc=$?
check "no silent overwrite" test $rc -eq 1
check "overwrite message" contains "$out" "already holds a training run (checkpoint.pt); pass --resume"
out=$("$vmpc" train-predictor --data "$tmp/d" --out "$tmp/p" --steps 5 --resume "${tiny[@]}" 2>&1)
check "resume" contains "$out" "steps 3 -> 5"
out=$("$vmpc" train-predictor --data "$tmp/d" --out "$tmp/q" --device cuda "${tiny[@]}" 2>&1)
check "cuda message" contains "$out" "this LibTorch has no CUDA"
out=$("$vmpc" train-predictor --data "$tmp/nope" --out "$tmp/q" "${tiny[@]}" 2>&1)
check "missing data" contains "$out" "dataset directory $tmp/nope does not exist or is not a directory"
check "plot" /usr/bin/python3 tools/plot_metrics.py "$tmp/p/metrics.csv" -o "$tmp/p/metrics.png"
check "plot png" test -s "$tmp/p/metrics.png"

reg=(--set 'model.down_widths=[4,4,4]' --set 'model.up_widths=[4,4,4]' --set train.batch_size=2
     --set train.val_batches=1 --set train.loader_threads=0 --log-level warn)
out=$("$vmpc" train-registration --data "$tmp/d" --out "$tmp/r" --steps 3 "${reg[@]}" 2>&1)
check "registration exit 0" test $? -eq 0
for f in model.pt registration.toml metrics.csv warped.png; do check "registration run has $f" test -s "$tmp/r/$f"; done
check "tracking metric" grep -q ",val,zero_flow_photometric_h1," "$tmp/r/metrics.csv"
out=$("$vmpc" train-registration --data "$tmp/d" --out "$tmp/s" --set curriculum.h_max=0 "${reg[@]}" 2>&1)
check "bad curriculum" contains "$out" "curriculum: need 1 <= h_start <= h_cap"

finish
