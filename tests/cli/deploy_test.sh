#!/usr/bin/env bash
# Usage: deploy_test.sh path/to/vmpc.  make-task, deploy and benchmark end to
# end at toy size: tiny models trained for 2 steps on synthetic data.
source "$(dirname "$0")/lib.sh"

"$vmpc" synth --out "$tmp/d" --trajectories 4 --cameras 2 --log-level warn >/dev/null
"$vmpc" train-predictor --data "$tmp/d" --out "$tmp/p" --steps 2 --set 'model.encoder_widths=[4,4,4]' \
  --set 'model.decoder_widths=[4,4]' --set train.horizon=3 --set train.batch_size=2 --set train.val_batches=1 \
  --set train.strip_samples=1 --set train.loader_threads=0 --log-level warn >/dev/null
"$vmpc" train-registration --data "$tmp/d" --out "$tmp/r" --steps 2 --set 'model.down_widths=[4,4,4]' \
  --set 'model.up_widths=[4,4,4]' --set train.batch_size=2 --set train.val_batches=1 --set train.loader_threads=0 \
  --log-level warn >/dev/null
check "tiny models" test -f "$tmp/p/model.pt" -a -f "$tmp/r/model.pt"
small=(--set 'cem.samples=[20,20]' --set cem.elite_fraction=0.1 --log-level warn)
# the configs' scene is the front camera of the shipped models; these models are two-camera
two=(--set 'sim.cameras=["front","side"]')

# make-task: a seeded simulated task as a file, the same for the same seed
out=$("$vmpc" make-task "${two[@]}" --task-seed 3 --task-set short --out "$tmp/t/short3.toml" 2>&1)
check "make-task exit 0" test $? -eq 0
check "make-task says distance" contains "$out" "task set short, seed 3"
for f in short3.toml short3_goal_front.png short3_goal_side.png short3_start_front.png; do
  check "task has $f" test -s "$tmp/t/$f"
done
"$vmpc" make-task "${two[@]}" --task-seed 3 --task-set short --out "$tmp/t2/short3.toml" >/dev/null 2>&1
check "make-task deterministic" cmp -s "$tmp/t/short3.toml" "$tmp/t2/short3.toml"
out=$("$vmpc" make-task "${two[@]}" --task-seed 3 --task-set medium --out "$tmp/t3.toml" 2>&1)
check "bad task set" contains "$out" "task set 'medium' does not exist; valid task sets are: long, short"

# deploy: one short episode from the task file, every output in its folder
out=$("$vmpc" deploy "${two[@]}" --predictor "$tmp/p" --registration "$tmp/r" --cost registration --task "$tmp/t/short3.toml" \
  --out "$tmp/ep" --steps 4 "${small[@]}" 2>&1)
check "deploy exit 0" test $? -eq 0
check "deploy summary" contains "$out" "cost registration, 4 steps (steps)"
for f in steps.csv result.json episode.mp4 strip.png task.toml i0_front.png i0_side.png frames/000.png frames/final.png \
         plans/000.png config.toml; do
  check "episode has $f" test -s "$tmp/ep/$f"
done
check "steps.csv rows" test "$(wc -l <"$tmp/ep/steps.csv")" -eq 5
check "result has cm" grep -q '"final_cm": [0-9]' "$tmp/ep/result.json"
out=$("$vmpc" deploy "${two[@]}" --predictor "$tmp/p" --cost oracle --task-seed 3 --task-set short --out "$tmp/ep2" --steps 2 \
  "${small[@]}" 2>&1)
check "deploy from a seed" test $? -eq 0

# deploy errors: name the flag, file or mismatch; nothing written
out=$("$vmpc" deploy "${two[@]}" --predictor "$tmp/p" --cost oracle --task "$tmp/t/short3.toml" --task-seed 3 --out "$tmp/x" 2>&1)
check "task twice" contains "$out" "give either --task FILE or --task-seed S (with --task-set long|short), not both"
out=$("$vmpc" deploy "${two[@]}" --predictor "$tmp/p" --cost sift --task-seed 3 --out "$tmp/x" 2>&1)
check "bad cost" contains "$out" "--cost 'sift' is not a cost; valid costs are: registration, propagation, tracker, oracle, do-nothing"
out=$("$vmpc" deploy "${two[@]}" --predictor "$tmp/p" --cost registration --task-seed 3 --out "$tmp/x" 2>&1)
check "registration needs a model" contains "$out" "--cost registration needs --registration runs/NAME"
awk '/^\[camera.side\]/{skip=1} /^\[sim\]/{skip=0} !skip' "$tmp/t/short3.toml" \
  | sed -e 's/^cameras = \["front", "side"\]/cameras = ["front"]/' > "$tmp/t/one.toml"
out=$("$vmpc" deploy "${two[@]}" --predictor "$tmp/p" --cost oracle --task "$tmp/t/one.toml" --out "$tmp/x" 2>&1)
check "camera mismatch" contains "$out" "the task's cameras [front] are not the robot's [front, side] (1 vs 2)"
sed -e 's/^goal_image = "short3_goal_side.png"/goal_image = "gone.png"/' "$tmp/t/short3.toml" > "$tmp/t/gone.toml"
out=$("$vmpc" deploy "${two[@]}" --predictor "$tmp/p" --cost oracle --task "$tmp/t/gone.toml" --out "$tmp/x" 2>&1)
check "missing goal image" contains "$out" "camera.side.goal_image = \"gone.png\": no such image"
sed -e '/^\[sim\]/,$d' "$tmp/t/short3.toml" > "$tmp/t/nosim.toml"
out=$("$vmpc" deploy "${two[@]}" --predictor "$tmp/p" --cost registration --registration "$tmp/r" \
  --task "$tmp/t/nosim.toml" --out "$tmp/x" 2>&1); rc=$?
check "a task without its scene on the simulator: exit 1" test $rc -eq 1
check "a task without its scene on the simulator: message" contains "$out" \
  "$tmp/t/nosim.toml has no [sim] table (the scene it was made in)"
check "nothing written on error" test ! -e "$tmp/x"
"$vmpc" synth --out "$tmp/small" --trajectories 2 --cameras 2 --set synth.image_height=24 --set synth.image_width=32 \
  --log-level warn >/dev/null
"$vmpc" train-predictor --data "$tmp/small" --out "$tmp/p24" --steps 1 --set 'model.encoder_widths=[4,4,4]' \
  --set 'model.decoder_widths=[4,4]' --set train.horizon=3 --set train.batch_size=2 --set train.val_batches=1 \
  --set train.strip_samples=1 --set train.loader_threads=0 --log-level warn >/dev/null
out=$("$vmpc" deploy "${two[@]}" --predictor "$tmp/p24" --cost oracle --task-seed 3 --out "$tmp/x" 2>&1); rc=$?
check "model mismatch exit 1" test $rc -eq 1
check "model mismatch" contains "$out" "predictor run $tmp/p24 was trained on 24x32 images but the robot gives 48x64"
check "nothing written on error" test ! -e "$tmp/x"
cp -r "$tmp/p" "$tmp/pbad"
sed -i '0,/^height = 48$/s//height = 24/' "$tmp/pbad/predictor.toml"
out=$("$vmpc" deploy "${two[@]}" --predictor "$tmp/pbad" --cost oracle --task-seed 3 --out "$tmp/x" 2>&1); rc=$?
check "inconsistent run folder exit 1" test $rc -eq 1
check "inconsistent run folder" contains "$out" "$tmp/pbad/predictor.toml: [model] is 24x64 but [data] says the images are 48x64"
check "nothing written on error" test ! -e "$tmp/x"
out=$("$vmpc" deploy "${two[@]}" --predictor "$tmp/p" --cost tracker --set tracker.box=1000 --task-seed 3 --out "$tmp/x" \
  --steps 1 "${small[@]}" 2>&1); rc=$?
check "tracker box exit 1" test $rc -eq 1
check "tracker box" contains "$out" "tracker.box must be 3 px to half the image's smaller side (24 px: the tracker"
check "nothing written on error" test ! -e "$tmp/x"
out=$("$vmpc" benchmark "${two[@]}" --predictor "$tmp/p" --out "$tmp/x" --costs tracker --tasks 1 --steps 1 \
  --set tracker.box=2 "${small[@]}" 2>&1); rc=$?
check "benchmark tracker box" contains "$out" "tracker.box must be 3 px to half the image's smaller side (24 px: the"
check "nothing written on error" test $rc -eq 1 -a ! -e "$tmp/x"

# --predictor sim: the simulator as the model, in the configs' front-camera scene
out=$("$vmpc" deploy --predictor sim --cost propagation --task-seed 3 --task-set short --out "$tmp/sim" --steps 3 \
  "${small[@]}" 2>&1)
check "deploy --predictor sim exit 0" test $? -eq 0
check "sim propagation is exact" contains "$out" "the propagation cost is then the exact propagation"
check "sim episode" test -s "$tmp/sim/result.json"
out=$("$vmpc" deploy --predictor sim --registration "$tmp/r" --cost registration --task-seed 3 --out "$tmp/x" 2>&1)
check "sim with other cameras" contains "$out" "registration run $tmp/r was trained on cameras [front, side] but the robot has [front]"
check "nothing written on error" test ! -e "$tmp/x"

# benchmark: the table, the plot, and a rerun that re-runs nothing
out=$("$vmpc" benchmark "${two[@]}" --predictor "$tmp/p" --out "$tmp/b" --costs oracle,tracker --tasks 1 --steps 2 \
  --set 'benchmark.task_sets=["short"]' --set deploy.write_frames=false "${small[@]}" 2>&1)
check "benchmark exit 0" test $? -eq 0
check "benchmark table" contains "$out" "| oracle |"
check "benchmark counts" contains "$out" "2 episodes run, 0 reused"
for f in episodes.csv summary.md curves.png config.toml episodes/short_00/oracle/result.json; do
  check "benchmark has $f" test -s "$tmp/b/$f"
done
out=$("$vmpc" benchmark "${two[@]}" --predictor "$tmp/p" --out "$tmp/b" --costs oracle,tracker --tasks 1 --steps 2 \
  --set 'benchmark.task_sets=["short"]' --set deploy.write_frames=false "${small[@]}" 2>&1)
check "benchmark resumes" contains "$out" "0 episodes run, 2 reused"
out=$("$vmpc" benchmark "${two[@]}" --predictor "$tmp/p" --out "$tmp/b2" --costs registration 2>&1)
check "benchmark needs registration" contains "$out" "the registration cost needs --registration runs/NAME"

# the plot from a tiny hand-made episodes.csv, and a clear error on a wrong file
cat > "$tmp/ep.csv" <<'CSV'
task_set,task,task_seed,cost,start_px,start_cm,final_px,final_cm,success,steps,plan_s,end
long,0,1,registration,25,30,5,4,1,120,1.0,steps
long,1,2,registration,25,30,20,18,0,120,1.0,steps
long,0,1,propagation,25,30,24,28,0,120,1.0,steps
long,1,2,propagation,25,30,22,25,0,120,1.0,steps
CSV
check "plot synthetic" /usr/bin/python3 tools/plot_benchmark.py "$tmp/ep.csv" -o "$tmp/ep.png"
check "plot png" test -s "$tmp/ep.png"
out=$(/usr/bin/python3 tools/plot_benchmark.py "$tmp/ep/steps.csv" -o "$tmp/x.png" 2>&1)
check "plot wrong file" contains "$out" "missing columns task_set, task, cost"

# the registration estimates binned by the true distance: two hand-made steps,
# one estimate on the goal with the object 10 px away, one following it
mkdir -p "$tmp/re/episodes/short_00/registration"
cat > "$tmp/re/episodes/short_00/registration/task.toml" <<'TOML'
cameras = ["front"]
[camera.front]
goal_points = [[30.0, 20.0]]
start_points = [[10.0, 20.0]]
TOML
cat > "$tmp/re/episodes/short_00/registration/steps.csv" <<'CSV'
step,front_start0_x,front_start0_y,front_start0_lambda,front_goal0_x,front_goal0_y,front_goal0_lambda,true_px
0,10.0,20.0,0.5,30.0,20.0,0.5,10.0
1,28.0,20.0,0.2,28.0,20.0,0.8,2.0
CSV
out=$(/usr/bin/python3 tools/registration_estimates.py "$tmp/re")
check "registration estimates, near bin" contains "$out" "| 0-3 px | 1 | 2.0 | 100 % | 18.0 | 0.20 |"
check "registration estimates, far bin" contains "$out" "| 9-12 px | 1 | 0.0 | 100 % | 0.0 | 0.50 |"
out=$(/usr/bin/python3 tools/registration_estimates.py "$tmp/b" 2>&1)
check "registration estimates need registration episodes" contains "$out" "no episodes/*/registration*/steps.csv"

# the plans' promises against the progress made: one hand-made solved episode,
# promised 1 px a step and 6 px over 2 steps
mkdir -p "$tmp/pr/episodes/long_00/oracle"
echo '{"success": true, "final_px": [9.0]}' > "$tmp/pr/episodes/long_00/oracle/result.json"
cat > "$tmp/pr/episodes/long_00/oracle/steps.csv" <<'CSV'
step,replanned,expected_px,promised_next_px,promised_end_px,true_px
0,1,10.0,9.0,4.0,10.0
1,1,9.5,8.5,3.5,9.5
2,0,,,,9.4
CSV
out=$(/usr/bin/python3 tools/promises.py "$tmp/pr" --horizon 2)
check "promises" contains "$out" "| $tmp/pr | 1 solved | 2 | 1.00 / 0.30 | 50 % of 2 | 6.00 / 0.55 | 0 % of 2 |"
out=$(/usr/bin/python3 tools/promises.py "$tmp/re" 2>&1)
check "promises need oracle episodes" contains "$out" "no episodes/*/oracle[_drawN]/steps.csv"
echo '{"success": false, "final_px": [2.0]}' > "$tmp/re/episodes/short_00/registration/result.json"
out=$(/usr/bin/python3 tools/promises.py "$tmp/re" --cost registration 2>&1)
check "promises need the promise columns" contains "$out" "missing columns replanned, expected_px"

finish
