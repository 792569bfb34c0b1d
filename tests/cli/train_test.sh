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
# integer flags out of range are errors naming the flag, never saturated
out=$("$vmpc" train-predictor --data "$tmp/d" --out "$tmp/q" --steps 99999999999999999999 "${tiny[@]}" 2>&1); rc=$?
check "--steps out of range: exit 1, nothing written" test $rc -eq 1 -a ! -e "$tmp/q"
check "--steps out of range: message" contains "$out" "--steps: '99999999999999999999' is not an integer from -9223372036854775808 to 9223372036854775807"
# growth: the trained run widened (the conv-LSTM levels by a whole multiple), at its step count
out=$("$vmpc" train-predictor --data "$tmp/d" --out "$tmp/g" --grow-from "$tmp/p" --steps 7 "${tiny[@]}" \
  --set 'model.encoder_widths=[6,8,8]' --set 'model.decoder_widths=[8,4]' 2>&1)
check "grow exit 0" test $? -eq 0
check "a grown run keeps the steps" contains "$out" "steps 5 -> 7"
check "grown widths" grep -q 'encoder_widths = \[6, 8, 8\]' "$tmp/g/predictor.toml"
check "a grown run keeps the metrics" grep -q "^5,val,psnr," "$tmp/g/metrics.csv"
wide=(--set 'model.encoder_widths=[6,8,8]' --set 'model.decoder_widths=[8,4]')
out=$("$vmpc" train-predictor --data "$tmp/d" --out "$tmp/g" --steps 8 --resume "${tiny[@]}" "${wide[@]}" 2>&1)
check "a grown run resumes" contains "$out" "steps 7 -> 8"
out=$("$vmpc" train-predictor --data "$tmp/d" --out "$tmp/g" --steps 9 --resume "${tiny[@]}" 2>&1); rc=$?
check "resumed with other widths: exit 1" test $rc -eq 1
check "resumed with other widths: message" contains "$out" "checkpoint.pt: cannot resume: its enc_convs.0.weight is [6, 3, 3, 3], the configured model's [4, 3, 3, 3]; resume with the settings the run was trained with (its config.toml)"
check "resumed with other widths: no backtrace" not_contains "$out" "frame #"
out=$("$vmpc" train-predictor --data "$tmp/d" --out "$tmp/g2" --grow-from "$tmp/p" "${tiny[@]}" \
  --set 'model.encoder_widths=[4,6,4]' 2>&1); rc=$?
check "not a growth: exit 1, nothing written" test $rc -eq 1 -a ! -e "$tmp/g2"
check "not a growth: message" contains "$out" "--grow-from $tmp/p: model.encoder_widths [4, 6, 4]: the conv-LSTM at level 1 grows by a whole multiple of its width 4"
out=$("$vmpc" train-predictor --data "$tmp/d" --out "$tmp/g" --grow-from "$tmp/p" --resume "${tiny[@]}" 2>&1)
check "grow or resume" contains "$out" "--grow-from starts a run from a trained one and --resume continues a run"
out=$("$vmpc" train-predictor --data "$tmp/d" --out "$tmp/g" --grow-from "$tmp/p" "${tiny[@]}" 2>&1)
check "grow into a run" contains "$out" "--grow-from: $tmp/g already holds a training run"
out=$("$vmpc" train-predictor --data "$tmp/d" --out "$tmp/g2" --grow-from "$tmp/d" "${tiny[@]}" 2>&1)
check "grow from a non-run" contains "$out" "$tmp/d: no checkpoint.pt"
out=$("$vmpc" train-predictor --data "$tmp/d" --out "$tmp/q" --device cuda "${tiny[@]}" 2>&1)
check "cuda message" contains "$out" "this LibTorch has no CUDA"
out=$("$vmpc" train-predictor --data "$tmp/d" --out "$tmp/q" --device 'c"pu' "${tiny[@]}" 2>&1)
check "a flag's string is escaped" contains "$out" "--device 'c\"pu' is not a device"
out=$("$vmpc" train-predictor --data "$tmp/nope" --out "$tmp/q" "${tiny[@]}" 2>&1)
check "missing data" contains "$out" "dataset directory $tmp/nope does not exist or is not a directory"
# bad model keys: exit 1 naming the key, no backtrace, nothing written
for bad in 'model.kernel_size=4' 'model.encoder_widths=[]' 'model.nz=-1' 'model.transform="warp"'; do
  out=$("$vmpc" train-predictor --data "$tmp/d" --out "$tmp/q" "${tiny[@]}" --set "$bad" 2>&1); rc=$?
  check "bad $bad exit 1" test $rc -eq 1 -a ! -e "$tmp/q"
  check "bad $bad names the key" contains "$out" ": ${bad%%=*} "
  check "bad $bad no backtrace" not_contains "$out" "frame #"
done
# data parallel: two ranks (c10d Gloo, a file store); only rank 0 writes the run folder
dp=("${tiny[@]}" --set "distributed.file_store=$tmp/store" --set distributed.timeout_s=120)
RANK=1 WORLD_SIZE=2 "$vmpc" train-predictor --data "$tmp/d" --out "$tmp/dp" --steps 3 "${dp[@]}" >"$tmp/rank1.log" 2>&1 &
rank1=$!
out=$(RANK=0 WORLD_SIZE=2 "$vmpc" train-predictor --data "$tmp/d" --out "$tmp/dp" --steps 3 "${dp[@]}" 2>&1)
check "rank 0 exit 0" test $? -eq 0
wait $rank1; check "rank 1 exit 0" test $? -eq 0
check "rank 0 summary" contains "$out" "steps 0 -> 3 at"
check "rank 0 says its rank" contains "$out" "(rank 0 of 2)"
check "rank 1 says its rank" grep -q "(rank 1 of 2)" "$tmp/rank1.log"
check "rank 0 wrote the run" test -s "$tmp/dp/model.pt" -a -s "$tmp/dp/metrics.csv" -a -s "$tmp/dp/checkpoint.pt"
"$vmpc" train-predictor --data "$tmp/d" --out "$tmp/dp" --steps 5 --resume "${tiny[@]}" >"$tmp/resume1.log" 2>&1
check "resume a 2-rank run with 1 process" grep -q "steps 3 -> 5" "$tmp/resume1.log"
out=$(RANK=0 WORLD_SIZE=2 "$vmpc" train-predictor --data "$tmp/d" --out "$tmp/dq" --steps 3 "${tiny[@]}" \
  --set "distributed.file_store=$tmp/store2" --set distributed.timeout_s=2 2>&1); rc=$?
check "lonely rank fails" test $rc -eq 1
check "lonely rank message" contains "$out" "distributed: rank 0 of 2 could not join the group"

check "plot" /usr/bin/python3 tools/plot_metrics.py "$tmp/p/metrics.csv" -o "$tmp/p/metrics.png"
check "plot png" test -s "$tmp/p/metrics.png"
check "campaign plot" /usr/bin/python3 tools/plot_campaign.py --predictor "$tmp/p" --registration "$tmp/nope" -o "$tmp/c.png"
check "campaign png" test -s "$tmp/c.png"
out=$(/usr/bin/python3 tools/plot_campaign.py --predictor "$tmp/nope" -o "$tmp/c2.png" 2>&1)
check "campaign plot needs a run" contains "$out" "no metrics.csv in $tmp/nope (a predictor run folder)"

reg=(--set 'model.down_widths=[4,4,4]' --set 'model.up_widths=[4,4,4]' --set train.batch_size=2
     --set train.val_batches=1 --set train.loader_threads=0 --log-level warn)
out=$("$vmpc" train-registration --data "$tmp/d" --out "$tmp/r" --steps 3 "${reg[@]}" 2>&1)
check "registration exit 0" test $? -eq 0
for f in model.pt registration.toml metrics.csv warped.png; do check "registration run has $f" test -s "$tmp/r/$f"; done
check "tracking metric" grep -q ",val,zero_flow_photometric_h1," "$tmp/r/metrics.csv"
out=$("$vmpc" train-registration --data "$tmp/d" --out "$tmp/s" --set curriculum.h_max=0 "${reg[@]}" 2>&1)
check "bad curriculum" contains "$out" "curriculum: need 1 <= h_start <= h_cap"
out=$("$vmpc" train-registration --data "$tmp/d" --out "$tmp/s" "${reg[@]}" --set 'model.down_widths=[]' 2>&1); rc=$?
check "bad registration widths" test $rc -eq 1
check "bad registration widths message" contains "$out" "model.down_widths must have 3 entries"

finish
