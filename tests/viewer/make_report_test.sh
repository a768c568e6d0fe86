#!/bin/sh
# make_report on the command line: refuses to write over its own input, names
# an unreadable file, leaves no report behind on failure, writes one on success.
# usage: make_report_test.sh MAKE_REPORT SOURCE_DIR WORK_DIR
set -u
tool=$1 src=$2 work=$3/make_report_test.$$
mkdir -p "$work" || exit 1
trap 'rm -rf "$work"' EXIT
fail=0 pass=0
check() { if eval "$2"; then pass=$((pass + 1)); echo "ok    $1"; else fail=$((fail + 1)); echo "FAIL  $1"; fi; }

cp "$src/examples/demo-session.csv" "$work/s.csv"
"$tool" --session "$work/s.csv" -o "$work/s.csv" 2> "$work/err"; rc=$?
check "the report is not written over its own input (exit 2)" '[ $rc -eq 2 ]'
check "the input is intact" 'cmp -s "$work/s.csv" "$src/examples/demo-session.csv"'
check "the message says so" 'grep -q "is also an input" "$work/err"'

"$tool" --session "$work/missing.csv" -o "$work/r.html" 2> "$work/err"; rc=$?
check "a missing input: exit 2, named" '[ $rc -eq 2 ] && grep -q "missing.csv: cannot open for reading" "$work/err"'
check "and no report" '[ ! -e "$work/r.html" ]'
"$tool" --avatar-yaw ninety --session "$work/s.csv" -o "$work/r.html" 2> "$work/err"; rc=$?
check "a yaw that is not a number: exit 2, named" '[ $rc -eq 2 ] && grep -q "ninety" "$work/err"'

"$tool" --session "$work/s.csv" --avatar-yaw 30 --title demo -o "$work/r.html" > "$work/out" 2> "$work/err"; rc=$?
if grep -q "no web viewer" "$work/err"; then
  echo "SKIP: this build has no viewer bundle"; exit 77
fi
check "a session alone makes a report (exit 0)" '[ $rc -eq 0 ] && [ -s "$work/r.html" ]'
check "with the data inlined" 'grep -q "id=\"deixis-data\">{\"format\":\"deixis-report\",\"version\":1,\"title\":\"demo\"" "$work/r.html"'
check "no temporary file is left beside it" '[ "$(ls "$work" | grep -c partial)" -eq 0 ]'
echo "$pass passed, $fail failed"
[ $fail -eq 0 ]
