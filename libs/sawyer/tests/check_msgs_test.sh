#!/usr/bin/env bash
# The message check that guards gencpp: our definitions give the checksums of
# every Intera version's messages, of both WSG-50 driver versions and of
# Debian's own message headers; a changed field list is caught and the file
# named.
set -uo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
expect() {  # expect NAME WANT_RC PATTERN COMMAND...
  local name=$1 want=$2 pattern=$3; shift 3
  out=$("$@" 2>&1); rc=$?
  if [[ $rc -ne $want ]] || ! grep -qF -- "$pattern" <<<"$out"; then echo "FAIL: $name (rc $rc): $out"; fail=1; fi
}
py=/usr/bin/python3
expect "5.2" 0 "intera_core_msgs/AssemblyState = 1dd1da5d897074cd1eece6cc0449a2eb" $py "$here/tools/check_msgs.py" "$here/msg" 5.2
expect "5.3" 0 "intera_core_msgs/RobotAssemblyState = df79ce5f75a6b23626e9fcdf1cc4d298, intera_core_msgs/SolvePositionIK = 7ae4607244c30c6c631f3693cd280e45" $py "$here/tools/check_msgs.py" "$here/msg" 5.3
expect "5.5" 0 "intera_core_msgs/SolvePositionIK = bfaf95727b5cb485d8a6213686b8ea37" $py "$here/tools/check_msgs.py" "$here/msg" 5.5
expect "wsg drivers" 0 "wsg_50_common/Status = 51c764be2e2c02863274a528dd8b3470, wsg_50_common/Status = df4c68ea9a7cc24bb5a7c719ff82374e" $py "$here/tools/check_msgs.py" "$here/msg" 5.3
expect "bad version" 1 "VMPC_INTERA_VERSION must be 5.2, 5.3 or 5.5, not '5.4'" $py "$here/tools/check_msgs.py" "$here/msg" 5.4
cp -r "$here/msg" "$tmp/msg"
sed -i 's/^float64 w$/float32 w/' "$tmp/msg/deps/geometry_msgs/msg/Quaternion.msg"
expect "changed dependency" 1 "deps/geometry_msgs/msg/Quaternion.msg: MD5" $py "$here/tools/check_msgs.py" "$tmp/msg" 5.3
cp "$here/msg/deps/geometry_msgs/msg/Quaternion.msg" "$tmp/msg/deps/geometry_msgs/msg/Quaternion.msg"
sed -i '/^int8 seed_mode$/d' "$tmp/msg/intera_core_msgs/srv/5.3/SolvePositionIK.srv"
expect "changed service" 1 "SolvePositionIK.srv: service MD5" $py "$here/tools/check_msgs.py" "$tmp/msg" 5.3
cp "$here/msg/intera_core_msgs/srv/5.3/SolvePositionIK.srv" "$tmp/msg/intera_core_msgs/srv/5.3/SolvePositionIK.srv"
# the defect of 2026-12: Intera 5.2's AssemblyState on a 5.3 robot
grep -v '^bool homed$' "$here/msg/intera_core_msgs/msg/5.3/RobotAssemblyState.msg" > "$tmp/msg/intera_core_msgs/msg/5.3/RobotAssemblyState.msg"
expect "5.2 state on 5.3" 1 "5.3/RobotAssemblyState.msg: MD5 " $py "$here/tools/check_msgs.py" "$tmp/msg" 5.3
cp "$here/msg/intera_core_msgs/msg/5.3/RobotAssemblyState.msg" "$tmp/msg/intera_core_msgs/msg/5.3/RobotAssemblyState.msg"
# and the WSG-50 status of no released driver: the current field list in float32
sed -i 's/^float64 /float32 /' "$tmp/msg/wsg_50_common/current/Status.msg"
expect "float32 wsg status" 1 "current/Status.msg: MD5 " $py "$here/tools/check_msgs.py" "$tmp/msg" 5.5
[[ $fail -eq 0 ]] && echo "check_msgs: all cases pass"
exit $fail
