#!/usr/bin/env bash
# Usage: cli_test.sh path/to/vmpc.  Exercises the CLI as a user would.
source "$(dirname "$0")/lib.sh"

# every subcommand has --help
for sub in collect train-predictor train-registration make-task deploy benchmark inspect synth; do
  out=$("$vmpc" "$sub" --help 2>&1); check "$sub --help exits 0" test $? -eq 0
done

# a missing required flag names it and exits non-zero
out=$("$vmpc" deploy --cost oracle --task-seed 1 2>&1); rc=$?
check "missing flag exits 1" test $rc -eq 1
check "missing flag named" contains "$out" "--predictor is required"

# synth writes trajectories and its effective config, and resumes
out=$("$vmpc" synth --out "$tmp/d" --trajectories 3 --seed 4 --cameras 2 --log-level warn 2>&1)
check "synth exit 0" test $? -eq 0
check "synth files" test -f "$tmp/d/traj_000002.h5" -a -f "$tmp/d/config.toml"
check "effective config has override" grep -q "seed = 4" "$tmp/d/config.toml"
out=$("$vmpc" synth --out "$tmp/d" --trajectories 4 --seed 4 --cameras 2 2>&1)
check "synth resume keeps 3" contains "$out" "1 written, 3 kept"
out=$("$vmpc" synth --out "$tmp/d" --trajectories 4 --seed 5 --cameras 2 2>&1); rc=$?
check "synth refuses another seed" test $rc -eq 1
check "synth refusal names file" contains "$out" "traj_000000.h5 was written with another synth config or seed"
check "effective config reparses" "$vmpc" synth --config "$tmp/d/config.toml" --out "$tmp/d" --log-level warn
out=$("$vmpc" synth --out "$tmp/s" --trajectories 1 --seed 18446744073709551615 2>&1); rc=$?
check "a seed beyond int64: exit 1, nothing written" test $rc -eq 1 -a ! -e "$tmp/s"
check "a seed beyond int64: message" contains "$out" "--seed: '18446744073709551615' is not an integer from -9223372036854775808 to 9223372036854775807"

# inspect summarises and writes a contact sheet
out=$("$vmpc" inspect "$tmp/d" --sheet "$tmp/sheet.png" 2>&1)
check "inspect exit 0" test $? -eq 0
check "inspect counts" contains "$out" "4 valid, 0 invalid"
check "inspect cameras" contains "$out" "2 (front, side)"
check "inspect sheet" test -s "$tmp/sheet.png"
# a data set fixed in Python: h5py writes str attributes as variable-length UTF-8
mkdir -p "$tmp/py" && cp "$tmp/d/traj_000000.h5" "$tmp/py/"
/usr/bin/python3 -c "
import h5py, sys
with h5py.File(sys.argv[1], 'r+') as f:
    f.attrs['camera_names'] = ['front', 'c\u00e4m']
    f.attrs['robot'] = 'sim'
" "$tmp/py/traj_000000.h5"
out=$("$vmpc" inspect "$tmp/py" 2>&1)
check "h5py-written strings read" contains "$out" "2 (front, cäm)"
# a flipped byte in one image chunk: inspect decodes every chunk, so the file is invalid
mkdir -p "$tmp/flip" && cp "$tmp/d/traj_000001.h5" "$tmp/flip/"
/usr/bin/python3 -c "
import h5py, sys
with h5py.File(sys.argv[1], 'r') as f:
    info = f['images'].id.get_chunk_info(1)
with open(sys.argv[1], 'r+b') as g:
    g.seek(info.byte_offset + info.size // 2); b = g.read(1)[0]
    g.seek(info.byte_offset + info.size // 2); g.write(bytes([b ^ 0xff]))
" "$tmp/flip/traj_000001.h5"
out=$("$vmpc" inspect "$tmp/flip" 2>&1); rc=$?
check "a corrupt image chunk: exit 1" test $rc -eq 1
check "a corrupt image chunk: invalid" contains "$out" "0 valid, 1 invalid"
check "a corrupt image chunk: named" contains "$out" "traj_000001.h5"
out=$("$vmpc" inspect "$tmp/flip" --no-images 2>&1); rc=$?
check "--no-images says what it checked" contains "$out" "every field of every file but the images (--no-images)"
check "--no-images: the rest is valid" test $rc -eq 0
echo garbage > "$tmp/d/traj_000009.h5"
out=$("$vmpc" inspect "$tmp/d" 2>&1); rc=$?
check "inspect reports invalid" contains "$out" "4 valid, 1 invalid"
check "inspect: one invalid file, exit 1" test $rc -eq 1
mkdir -p "$tmp/empty"
out=$("$vmpc" inspect "$tmp/empty" 2>&1); rc=$?
check "inspect: an empty directory, exit 1" test $rc -eq 1
check "inspect: an empty directory, said" contains "$out" "(no valid trajectories)"

# config errors name the key and the file
printf '[synth]\nseed = 1\nsigma_zz = 2\n' > "$tmp/bad.toml"
out=$("$vmpc" synth --config "$tmp/bad.toml" --out "$tmp/e" 2>&1); rc=$?
check "unknown key exit 1" test $rc -eq 1
check "unknown key message" contains "$out" "$tmp/bad.toml: unknown key 'synth.sigma_zz'"
out=$("$vmpc" synth --out "$tmp/e" --set explore.sigma_xy=wide 2>&1); rc=$?
check "bad type exit 1" test $rc -eq 1
check "bad type message" contains "$out" "key 'explore.sigma_xy' must be a number, got a string 'wide'"
out=$("$vmpc" synth --out "$tmp/e" --cameras 3 2>&1)
check "bad value message" contains "$out" "synth.num_cameras must be 1 or 2, got 3"
out=$("$vmpc" synth --out "$tmp/e" --log-level loud 2>&1)
check "bad log level" contains "$out" "valid values are: trace, debug, info, warn, error, off"
check "no output on error" test ! -e "$tmp/e/traj_000000.h5"
# a 100 kB value is not echoed whole, neither by the config reader nor by the flag parser
huge=$(head -c 100000 /dev/zero | tr '\0' x)
out=$("$vmpc" synth --out "$tmp/e" --set "$huge=1" 2>&1); rc=$?
check "huge --set: exit 1" test $rc -eq 1
check "huge --set: cut" contains "$out" " more characters)"
check "huge --set: short" test "${#out}" -lt 3000
out=$("$vmpc" synth --out "$tmp/e" --log-level "$huge" 2>&1); rc=$?
check "huge flag value: exit 1" test $rc -eq 1
check "huge flag value: cut" test "${#out}" -lt 3000 -a "${#out}" -gt 0

# one run per output directory: a second writer is refused while the first holds the lock
mkdir -p "$tmp/locked"
exec 9>"$tmp/locked/.vmpc.lock"
flock 9  # this shell is the other run
out=$("$vmpc" collect --config configs/collect/sim.toml --out "$tmp/locked" --trajectories 1 2>&1); rc=$?
exec 9>&-
check "locked directory exit 1" test $rc -eq 1
check "locked directory message" contains "$out" "$tmp/locked is in use by another vmpc run; collect needs it to itself"
check "nothing written into a locked directory" test ! -e "$tmp/locked/traj_000000.h5"

# no shell: quotes and \$(...) in --out are characters of a directory name
odd="$tmp/b'\$(touch $tmp/injected)'"
out=$("$vmpc" benchmark --config configs/benchmark/sim_push_cpu.toml --predictor sim --costs do-nothing --tasks 1 \
  --steps 1 --out "$odd" --log-level warn 2>&1); rc=$?
check "odd --out exit 0" test $rc -eq 0
check "odd --out is the directory" test -f "$odd/episodes.csv"
check "odd --out ran nothing" test ! -e "$tmp/injected"

finish
