#!/usr/bin/env bash
# The message check that guards gencpp: our definitions give the checksums of
# both Intera versions and of Debian's own message headers; a changed field
# list is caught and the file named.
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
expect "5.3" 0 "SolvePositionIK = Intera 5.3 (7ae4607244c30c6c631f3693cd280e45)" $py "$here/tools/check_msgs.py" "$here/msg" 5.3
expect "5.5" 0 "SolvePositionIK = Intera 5.5 (bfaf95727b5cb485d8a6213686b8ea37)" $py "$here/tools/check_msgs.py" "$here/msg" 5.5
expect "bad version" 1 "VMPC_INTERA_VERSION must be 5.3 or 5.5, not '5.4'" $py "$here/tools/check_msgs.py" "$here/msg" 5.4
cp -r "$here/msg" "$tmp/msg"
sed -i 's/^float64 w$/float32 w/' "$tmp/msg/deps/geometry_msgs/msg/Quaternion.msg"
expect "changed dependency" 1 "deps/geometry_msgs/msg/Quaternion.msg: MD5" $py "$here/tools/check_msgs.py" "$tmp/msg" 5.3
cp "$here/msg/deps/geometry_msgs/msg/Quaternion.msg" "$tmp/msg/deps/geometry_msgs/msg/Quaternion.msg"
sed -i '/^int8 seed_mode$/d' "$tmp/msg/intera_core_msgs/srv/5.3/SolvePositionIK.srv"
expect "changed service" 1 "SolvePositionIK.srv: service MD5" $py "$here/tools/check_msgs.py" "$tmp/msg" 5.3
[[ $fail -eq 0 ]] && echo "check_msgs: all cases pass"
exit $fail
