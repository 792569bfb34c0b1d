# Shared by the CLI test scripts: a temp dir, check/contains, the summary.
# Usage in a script:  source "$(dirname "$0")/lib.sh"; ...; finish
set -uo pipefail
vmpc=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pass=0 fail=0
check() {  # check NAME COMMAND...: counts a pass when COMMAND succeeds
  local name=$1; shift
  if "$@"; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL: $name"; fi
}
contains() { grep -qF -- "$2" <<<"$1" || { echo "  output was: $1"; false; }; }
not_contains() { ! grep -qF -- "$2" <<<"$1" || { echo "  output was: $1"; false; }; }
finish() {
  echo "$pass passed, $fail failed"
  test "$fail" -eq 0
}
