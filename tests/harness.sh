# The shell tests' shared harness (sourced): a temporary folder removed on exit, pass and
# fail counts, and `expect CODE PATTERN -- command...`: the exit code, and PATTERN in the
# output (a fixed string; EXPECT_REGEX=1 before sourcing makes it a basic grep regex). End a
# test with `finish`, which prints the plain "N passed, N failed" line and sets the status.
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { echo "FAIL: $*"; fail=$((fail + 1)); }
expect() {
  local code=$1 pat=$2 mode=-F
  [ "${EXPECT_REGEX:-0}" = 1 ] && mode=-G
  shift 3
  out=$("$@" 2>&1)
  rc=$?
  [ "$rc" = "$code" ] || { bad "exit $rc (wanted $code): $*"; echo "$out" | tail -5; return; }
  echo "$out" | grep -q $mode -- "$pat" || { bad "no '$pat' in output of: $*"; echo "$out" | tail -5; return; }
  ok
}
finish() {
  echo "$pass passed, $fail failed"
  [ "$fail" = 0 ]
}
