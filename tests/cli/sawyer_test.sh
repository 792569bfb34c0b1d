#!/usr/bin/env bash
# Usage: sawyer_test.sh path/to/vmpc path/to/fake_sawyer.  `vmpc collect`,
# `make-task`, `deploy` (incl. --dry-run), `preview` and `benchmark` with
# --robot sawyer against the fake Sawyer on a real rosmaster; the errors.
source "$(dirname "$0")/lib.sh"
fake=$2
port=$(/usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI=http://127.0.0.1:$port ROS_IP=127.0.0.1 ROS_HOME=$tmp/ros
unset DISPLAY WAYLAND_DISPLAY
/usr/bin/rosmaster --core -p "$port" >"$tmp/master.log" 2>&1 &
master=$!
"$fake" >"$tmp/fake.log" 2>&1 &
fakepid=$!
trap 'kill $fakepid $master 2>/dev/null; wait 2>/dev/null; rm -rf "$tmp"' EXIT
fast=(--set sawyer.move_duration=0.1 --set sawyer.neutral_duration=0.2 --set 'sawyer.neutral_joints=[0.62,0,0.3,0,0,0,0]'
      --log-level warn)

# collect on the (fake) arm; the data train the models for the rest
out=$("$vmpc" collect --config configs/collect/sawyer.toml --out "$tmp/d" --trajectories 4 "${fast[@]}" 2>&1)
check "collect exit 0" test $? -eq 0
check "collect summary" contains "$out" "4 written, 0 kept (already complete), 0 failed"
out=$("$vmpc" inspect "$tmp/d" 2>&1)
check "data from the sawyer" contains "$out" "robot         sawyer"
out=$("$vmpc" collect --config configs/collect/sawyer.toml --out "$tmp/d2" --workers 2 "${fast[@]}" 2>&1)
check "one arm" contains "$out" "--workers 2: a real robot is one arm; use --workers 1 with --robot sawyer"
out=$("$vmpc" collect --config configs/collect/sim.toml --robot sawyer --out "$tmp/d3" 2>&1)
check "sim config refused" contains "$out" "configs/collect/sim.toml describes the simulation ([sim]); --robot sawyer needs a Sawyer config"

"$vmpc" train-predictor --data "$tmp/d" --out "$tmp/p" --steps 2 --set 'model.encoder_widths=[4,4,4]' \
  --set 'model.decoder_widths=[4,4]' --set train.horizon=3 --set train.batch_size=2 --set train.val_batches=1 \
  --set train.strip_samples=1 --set train.loader_threads=0 --log-level warn >/dev/null 2>&1
"$vmpc" train-registration --data "$tmp/d" --out "$tmp/r" --steps 2 --set 'model.down_widths=[4,4,4]' \
  --set 'model.up_widths=[4,4,4]' --set train.batch_size=2 --set train.val_batches=1 --set train.loader_threads=0 \
  --log-level warn >/dev/null 2>&1
check "models trained on sawyer data" test -f "$tmp/p/model.pt" -a -f "$tmp/r/model.pt"
cfg=(--config configs/deploy/sawyer.toml "${fast[@]}")
small=(--set 'cem.samples=[20,20]' --set cem.elite_fraction=0.1)

# make-task: the goal scene's frames + the goal points (no display: --point)
out=$("$vmpc" make-task "${cfg[@]}" --out "$tmp/t/goal.toml" --point front:40,20 --point side:20,30 2>&1)
check "make-task exit 0" test $? -eq 0
check "make-task message" contains "$out" "goal images of 2 cameras from the sawyer; goal point (front) [40, 20]"
check "task goal image" test -s "$tmp/t/goal_goal_front.png"
check "task has no start" bash -c "! grep -q start_points '$tmp/t/goal.toml'"
out=$("$vmpc" make-task "${cfg[@]}" --out "$tmp/t/x.toml" 2>&1)
check "no display, no points" contains "$out" "no display to click the goal position of the object (d_g) on: pass them as --point cam:x,y"
out=$("$vmpc" make-task "${cfg[@]}" --out "$tmp/t/x.toml" --point front:40,20 --point top:1,1 2>&1)
check "unknown camera" contains "$out" "--point 'top:1,1': no camera 'top' on this robot"
out=$("$vmpc" make-task "${cfg[@]}" --out "$tmp/t/x.toml" --point front:70,20 --point side:1,1 2>&1)
check "point outside" contains "$out" "--point 'front:70,20' is outside the 64x48 image"

# deploy: d_0 from --point on the first frame (I_0), a few real steps
out=$("$vmpc" deploy "${cfg[@]}" "${small[@]}" --task "$tmp/t/goal.toml" --predictor "$tmp/p" --registration "$tmp/r" \
  --cost registration --point front:20,20 --point side:30,30 --steps 3 --out "$tmp/ep" 2>&1)
check "deploy exit 0" test $? -eq 0
check "deploy summary" contains "$out" "cost registration, 3 steps (steps)"
for f in steps.csv result.json i0_front.png frames/final.png plans/000.png; do
  check "episode has $f" test -s "$tmp/ep/$f"
done
check "estimated distance on a real robot" grep -q '"final_px_source": "estimate"' "$tmp/ep/result.json"
out=$("$vmpc" deploy "${cfg[@]}" "${small[@]}" --task "$tmp/t/goal.toml" --predictor "$tmp/p" --cost propagation \
  --point front:20,20 --point side:30,30 --dry-run --out "$tmp/dry" 2>&1)
check "dry run" contains "$out" "dry run: the plan is in $tmp/dry/plan.csv"
check "dry run did not step" test "$(wc -l <"$tmp/dry/steps.csv")" -eq 2
check "plan.csv" test "$(wc -l <"$tmp/dry/plan.csv")" -eq 16
out=$("$vmpc" deploy "${cfg[@]}" --task "$tmp/t/goal.toml" --predictor "$tmp/p" --cost oracle --point front:20,20 \
  --point side:30,30 --out "$tmp/x" 2>&1)
check "no oracle on a robot" contains "$out" "--cost oracle needs the simulation's true object positions"
out=$("$vmpc" deploy "${cfg[@]}" --task-seed 3 --predictor "$tmp/p" --cost propagation --out "$tmp/x" 2>&1)
check "no seeded task on a robot" contains "$out" "--robot sawyer needs --task FILE"

# preview: the 48x64 images as PNG sheets where there is no display
out=$("$vmpc" preview "${cfg[@]}" --out "$tmp/pv" --frames 2 2>&1)
check "preview" contains "$out" "preview 1: camera side 160x120 native -> 64x48"
check "preview png" test -s "$tmp/pv/preview_001.png"

# benchmark: the operator's answers on stdin (Enter, d_0, final position)
answers=$'\nfront:20,20 side:30,30\nfront:38,21 side:20,30\n\nfront:20,20 side:30,30\nfront:10,10 side:20,30\n'
out=$("$vmpc" benchmark --config configs/benchmark/sawyer_push.toml "${fast[@]}" "${small[@]}" --set deploy.steps=2 \
  --tasks "$tmp/t/goal.toml" --costs registration,propagation --predictor "$tmp/p" --registration "$tmp/r" \
  --out "$tmp/b" <<<"$answers" 2>&1)
check "benchmark exit 0" test $? -eq 0
check "benchmark table" contains "$out" "| registration | 100 % (1/1) | 100 % (1/1) | - | - |"
check "benchmark table 2" contains "$out" "| propagation | 0 % (0/1) | 0 % (0/1) | - | - |"
check "episodes.csv" test "$(wc -l <"$tmp/b/episodes.csv")" -eq 3
out=$("$vmpc" benchmark --config configs/benchmark/sawyer_push.toml "${fast[@]}" --tasks "$tmp/t/goal.toml" \
  --costs registration,propagation --predictor "$tmp/p" --registration "$tmp/r" --out "$tmp/b" </dev/null 2>&1)
check "benchmark resumes" contains "$out" "0 episodes run, 2 reused"

# safety, end to end: the arm is disabled and collect says so
kill $fakepid; wait $fakepid 2>/dev/null
out=$("$vmpc" collect --config configs/collect/sawyer.toml --out "$tmp/d4" --trajectories 1 "${fast[@]}" \
  --set sawyer.startup_timeout=0.5 2>&1)
check "no robot: exit 1" test $? -ne 0
check "no robot: named" contains "$out" "sawyer: no endpoint state on /robot/limb/right/endpoint_state after 0.5 s"
kill $master; wait $master 2>/dev/null
out=$("$vmpc" make-task "${cfg[@]}" --out "$tmp/t/x.toml" 2>&1)
check "no master" contains "$out" "no ROS master at ROS_MASTER_URI=http://127.0.0.1:$port; start it (roscore)"
finish
